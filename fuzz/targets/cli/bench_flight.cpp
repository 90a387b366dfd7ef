// The command line of demos/bench_flight.cpp as the program defines it: the demo is compiled here with its
// main renamed, and its parse() runs on the words the fuzz target builds.
#define main bench_flight_main
#include "../../../demos/bench_flight.cpp"
#undef main

std::optional<int> fuzzParse_bench_flight(int argc, char** argv)
{
    Options options;
    return parse(argc, argv, options);
}
