/* placeholder: coupled */
typedef int cpd_placeholder_coupled;
