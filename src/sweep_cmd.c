/* placeholder: sweep_cmd */
typedef int cpd_placeholder_sweep_cmd;
