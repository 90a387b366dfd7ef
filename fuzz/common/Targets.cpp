#include "Targets.h"

namespace ompl_mav::fuzz
{

const std::vector<std::string>& targetNames()
{
    static const std::vector<std::string> names{"problem_file", "octomap", "command_line", "planning"};
    return names;
}

Target targetByName(const std::string& name)
{
    if (name == "problem_file")
        return &problemFile;
    if (name == "octomap")
        return &octoMap;
    if (name == "command_line")
        return &commandLine;
    if (name == "planning")
        return &planning;
    return nullptr;
}

} // namespace ompl_mav::fuzz
