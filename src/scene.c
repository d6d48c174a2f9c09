/* placeholder: scene */
typedef int cpd_placeholder_scene;
