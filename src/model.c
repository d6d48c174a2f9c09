/* placeholder: model */
typedef int cpd_placeholder_model;
