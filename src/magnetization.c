/* placeholder: magnetization */
typedef int cpd_placeholder_magnetization;
