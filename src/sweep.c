/* placeholder: sweep */
typedef int cpd_placeholder_sweep;
