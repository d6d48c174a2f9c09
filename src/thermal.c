/* placeholder: thermal */
typedef int cpd_placeholder_thermal;
