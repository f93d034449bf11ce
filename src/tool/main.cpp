#include <cstdio>
int main() { std::puts("vfix: the tool is being built"); return 0; }
