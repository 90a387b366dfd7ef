// The command line of demos/parallel_plan_compare.cpp as the program defines it: the demo is compiled here
// with its main renamed, and its parse() runs on the words the fuzz target builds.
#define main parallel_plan_compare_main
#include "../../../demos/parallel_plan_compare.cpp"
#undef main

std::optional<int> fuzzParse_parallel_plan_compare(int argc, char** argv)
{
    Options options;
    return parse(argc, argv, options);
}
