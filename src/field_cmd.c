/* placeholder: field_cmd */
typedef int cpd_placeholder_field_cmd;
