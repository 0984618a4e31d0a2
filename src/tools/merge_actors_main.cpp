// bamddpg_merge_actors: one actors checkpoint holding the members of several (of one shape), so
// that the mean of all their actions drives: a run's last lap checks as one ensemble, say.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "bamddpg/learning/checkpoint.h"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fputs(
        "usage: bamddpg_merge_actors OUT.ckpt IN.ckpt IN.ckpt...\n"
        "  OUT holds every member of the INs, in their order (actors only); the INs must share\n"
        "  their actors' shape.\n",
        stderr);
    return 2;
  }
  try {
    const std::vector<std::string> inputs(argv + 2, argv + argc);
    const int members = bamddpg::mergeActors(inputs, argv[1]);
    std::printf("bamddpg_merge_actors: %s holds %d members of %zu checkpoints\n", argv[1], members, inputs.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bamddpg_merge_actors: %s\n", e.what());
    return 1;
  }
}
