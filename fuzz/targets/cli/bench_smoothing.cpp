// The command line of demos/bench_smoothing.cpp as the program defines it: the demo is compiled here with its
// main renamed, and its parse() runs on the words the fuzz target builds.
#define main bench_smoothing_main
#include "../../../demos/bench_smoothing.cpp"
#undef main

std::optional<int> fuzzParse_bench_smoothing(int argc, char** argv)
{
    Options options;
    return parse(argc, argv, options);
}
