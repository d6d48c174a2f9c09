/* placeholder: scenario */
typedef int cpd_placeholder_scenario;
