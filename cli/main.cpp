#include <iostream>
int main() { std::cout << "traverse\n"; return 0; }
