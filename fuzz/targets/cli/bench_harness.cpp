// The command line of demos/bench_harness.cpp as the program defines it: the demo is compiled here with its
// main renamed, and its parse() runs on the words the fuzz target builds.
#define main bench_harness_main
#include "../../../demos/bench_harness.cpp"
#undef main

std::optional<int> fuzzParse_bench_harness(int argc, char** argv)
{
    unsigned runs = 1000;
    return parse(argc, argv, runs);
}
