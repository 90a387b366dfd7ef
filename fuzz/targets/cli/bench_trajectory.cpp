// The command line of demos/bench_trajectory.cpp as the program defines it: the demo is compiled here with
// its main renamed, and its parse() runs on the words the fuzz target builds.
#define main bench_trajectory_main
#include "../../../demos/bench_trajectory.cpp"
#undef main

std::optional<int> fuzzParse_bench_trajectory(int argc, char** argv)
{
    Options options;
    return parse(argc, argv, options);
}
