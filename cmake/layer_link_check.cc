// The program of a layer's link check (salientgs_check_layer): it is linked with the whole
// archive of one library and that library's own links, so every symbol the library uses
// must come from a library below it.
int main() { return 0; }
