// The command line of demos/mav_plan.cpp as the program defines it: the demo is compiled here with its main
// renamed, and its parse() runs on the words the fuzz target builds.
#define main mav_plan_main
#include "../../../demos/mav_plan.cpp"
#undef main

std::optional<int> fuzzParse_mav_plan(int argc, char** argv)
{
    Options options;
    return parse(argc, argv, options);
}
