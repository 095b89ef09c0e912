/* `jounce demo`: the main job of the README. */
#include "cli/cli.h"
int cmd_demo(int argc, char **argv) {
  (void)argc, (void)argv;
  return EXIT_OTHER;
}
