/* placeholder: run */
typedef int cpd_placeholder_run;
