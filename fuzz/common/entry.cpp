// The libFuzzer entry point of one target: OMPL_MAV_FUZZ_TARGET names its function in Targets.h.
#include "Targets.h"

#include <ompl/util/Console.h>

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    return ompl_mav::fuzz::OMPL_MAV_FUZZ_TARGET(data, size);
}
