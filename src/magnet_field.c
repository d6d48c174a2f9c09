/* placeholder: magnet_field */
typedef int cpd_placeholder_magnet_field;
