// The command line of demos/bench_mapping.cpp as the program defines it: the demo is compiled here with its
// main renamed, and its parse() runs on the words the fuzz target builds.
#define main bench_mapping_main
#include "../../../demos/bench_mapping.cpp"
#undef main

std::optional<int> fuzzParse_bench_mapping(int argc, char** argv)
{
    Options options;
    return parse(argc, argv, options);
}
