/* placeholder: cli */
typedef int cpd_placeholder_cli;
