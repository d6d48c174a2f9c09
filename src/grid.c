/* placeholder: grid */
typedef int cpd_placeholder_grid;
