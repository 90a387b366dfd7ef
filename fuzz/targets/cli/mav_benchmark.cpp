// The command line of demos/mav_benchmark.cpp as the program defines it: the demo is compiled here with its
// main renamed, and its parse() runs on the words the fuzz target builds.
#define main mav_benchmark_main
#include "../../../demos/mav_benchmark.cpp"
#undef main

std::optional<int> fuzzParse_mav_benchmark(int argc, char** argv)
{
    Options options;
    return parse(argc, argv, options);
}
