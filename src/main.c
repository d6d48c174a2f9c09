/* placeholder: main */
typedef int cpd_placeholder_main;
int main(void){return 0;}
