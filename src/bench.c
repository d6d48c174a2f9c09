/* placeholder: bench */
typedef int cpd_placeholder_bench;
