// unfold: command-line front end. Each command lives in apps/commands/.
#include <cstdio>
int main(int argc, char** argv) {
  std::fprintf(stderr, "unfold: error: no command yet\n");
  return 1;
}
