// The command line of demos/make_storey_map.cpp as the program defines it: the demo is compiled here with its
// main renamed, and its parse() runs on the words the fuzz target builds.
#define main make_storey_map_main
#include "../../../demos/make_storey_map.cpp"
#undef main

std::optional<int> fuzzParse_make_storey_map(int argc, char** argv)
{
    std::string out = "demos/problems/storey.bt";
    return parse(argc, argv, out);
}
