#include "CommandLine.h"

#include <ompl_mav/environment/OctoMapIO.h>
#include <ompl_mav/environment/WorldGenerators.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

namespace po = boost::program_options;

namespace ompl_mav::cli
{
namespace
{
std::string quoted(const std::string& name)
{
    return "'--" + name + "'";
}

std::string joined(const std::vector<std::string>& words, const char* separator)
{
    std::string out;
    for (const std::string& w : words)
        out += (out.empty() ? "" : separator) + w;
    return out;
}

std::string shortest(double value)
{
    std::ostringstream out;
    out.precision(15);
    out << value;
    return out.str();
}

double checked(const std::string& name, const std::string& text, const Range& range)
{
    const double v = parseNumber(name, text);
    if (!range.contains(v))
        throw UsageError("option " + quoted(name) + " must be in " + range.text() + ", got '" + text + "'");
    return v;
}

template <class Integer>
Integer checkedInteger(const std::string& name, const std::string& text, Integer lo, Integer hi)
{
    const std::uint64_t v = parseInteger(name, text);
    if (v < lo || v > hi)
        throw UsageError("option " + quoted(name) + " must be an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], got '" + text + "'");
    return static_cast<Integer>(v);
}

// A value that Boost stores as text, converted and checked by `convert` into the bound variable when
// notify() runs.
po::typed_value<std::string>* convertedText(const char* valueName,
                                            std::function<void(const std::string&)> convert)
{
    return po::value<std::string>()->value_name(valueName)->notifier(std::move(convert));
}
std::string withRange(const char* help, std::uint64_t lo, std::uint64_t hi)
{
    return std::string(help) + " [" + std::to_string(lo) + ", " +
           (hi == std::numeric_limits<std::uint64_t>::max() ? std::string("2^64)")
                                                            : std::to_string(hi) + "]");
}

// Boost takes the word after an option that needs a value as that value even when it is another option
// ("--seed --radius 1"); such a value is missing.
void requireValues(const po::options_description& all, const std::vector<std::string>& words)
{
    for (std::size_t i = 0; i < words.size(); ++i)
    {
        // "--" alone names no option (a value "--" is its option's, and a bad one)
        if (words[i].rfind("--", 0) != 0 || words[i].size() == 2 || words[i].find('=') != std::string::npos)
            continue;
        const po::option_description* option = all.find_nothrow(words[i].substr(2), false);
        if (option && option->semantic()->min_tokens() > 0 &&
            (i + 1 == words.size() || (words[i + 1].rfind("--", 0) == 0 && words[i + 1].size() > 2)))
            throw UsageError("the required argument for option '" + words[i] + "' is missing");
    }
}
} // namespace

std::string Range::text() const
{
    const bool unboundedHigh = hi >= std::numeric_limits<double>::max();
    return std::string(openLow ? "(" : "[") + shortest(lo) + ", " +
           (unboundedHigh ? "inf)" : shortest(hi) + "]");
}

double parseNumber(const std::string& option, const std::string& text)
{
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(begin, &end);
    // strtod also reads hexadecimal ("0x10"): decimal only
    const bool whole = !text.empty() && end == begin + text.size() &&
                       !std::isspace(static_cast<unsigned char>(text[0])) &&
                       text.find_first_of("xX") == std::string::npos;
    if (!whole || errno == ERANGE || !std::isfinite(v))
        throw UsageError("option " + quoted(option) + " expects a finite number, got '" + text + "'");
    return v;
}

std::uint64_t parseInteger(const std::string& option, const std::string& text)
{
    const bool digits =
        !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos;
    errno = 0;
    const unsigned long long v = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
    if (!digits || errno == ERANGE)
        throw UsageError("option " + quoted(option) + " expects a non-negative integer, got '" + text + "'");
    return static_cast<std::uint64_t>(v);
}

OptionGroup& OptionGroup::flag(const char* name, bool& target, const char* help)
{
    description_.add_options()(name, po::bool_switch(&target), help);
    return *this;
}

OptionGroup& OptionGroup::negatedFlag(const char* name, bool& target, const char* help)
{
    const std::string negated = std::string("no-") + name;
    description_.add_options()(
        negated.c_str(), po::bool_switch()->notifier([&target](bool given) { target = target && !given; }),
        help);
    return *this;
}

OptionGroup& OptionGroup::text(const char* name, std::string& target, const char* help, const char* valueName)
{
    description_.add_options()(name, po::value(&target)->value_name(valueName), help);
    return *this;
}

OptionGroup& OptionGroup::choice(const char* name, std::string& target, std::vector<std::string> choices,
                                 const char* help)
{
    const std::string option = name;
    description_.add_options()(
        name,
        convertedText("NAME",
                      [&target, option, choices](const std::string& text)
                      {
                          if (std::find(choices.begin(), choices.end(), text) == choices.end())
                              throw UsageError("option " + quoted(option) + " must be one of " +
                                               joined(choices, ", ") + ", got '" + text + "'");
                          target = text;
                      }),
        help);
    return *this;
}

OptionGroup& OptionGroup::number(const char* name, double& target, Range range, const char* help)
{
    const std::string option = name;
    const std::string described = std::string(help) + " " + range.text();
    description_.add_options()(name,
                               convertedText("X", [&target, option, range](const std::string& text)
                                             { target = checked(option, text, range); }),
                               described.c_str());
    return *this;
}

OptionGroup& OptionGroup::integer(const char* name, unsigned& target, unsigned lo, unsigned hi,
                                  const char* help)
{
    const std::string option = name;
    description_.add_options()(name,
                               convertedText("N", [&target, option, lo, hi](const std::string& text)
                                             { target = checkedInteger<unsigned>(option, text, lo, hi); }),
                               withRange(help, lo, hi).c_str());
    return *this;
}

OptionGroup& OptionGroup::integer(const char* name, std::uint64_t& target, std::uint64_t lo, std::uint64_t hi,
                                  const char* help)
{
    const std::string option = name;
    description_.add_options()(
        name,
        convertedText("N", [&target, option, lo, hi](const std::string& text)
                      { target = checkedInteger<std::uint64_t>(option, text, lo, hi); }),
        withRange(help, lo, hi).c_str());
    return *this;
}

OptionGroup& OptionGroup::point(const char* name, std::optional<Eigen::Vector3d>& target, Range range,
                                const char* help)
{
    const std::string option = name;
    description_.add_options()(
        name,
        po::value<std::vector<std::string>>()->multitoken()->value_name("X Y Z")->notifier(
            [&target, option, range](const std::vector<std::string>& words)
            {
                if (words.size() != 3)
                    throw UsageError("option " + quoted(option) + " expects three numbers x y z, got '" +
                                     joined(words, " ") + "'");
                Eigen::Vector3d p;
                for (int a = 0; a < 3; ++a)
                    p[a] = checked(option, words[static_cast<std::size_t>(a)], range);
                target = p;
            }),
        (std::string(help) + ", each in " + range.text()).c_str());
    return *this;
}

OptionGroup& OptionGroup::list(const char* name, std::vector<std::string>& target,
                               std::vector<std::string> choices, const char* help)
{
    const std::string option = name;
    description_.add_options()(
        name,
        po::value<std::vector<std::string>>()->multitoken()->value_name("NAME...")->notifier(
            [&target, option, choices](const std::vector<std::string>& words)
            {
                std::vector<std::string> names;
                for (const std::string& word : words)
                {
                    std::stringstream in(word);
                    for (std::string item; std::getline(in, item, ',');)
                    {
                        if (item.empty() || (!choices.empty() && std::find(choices.begin(), choices.end(),
                                                                           item) == choices.end()))
                            throw UsageError("option " + quoted(option) + " takes names among " +
                                             joined(choices, ", ") + ", got '" + item + "'");
                        names.push_back(item);
                    }
                }
                if (names.empty())
                    throw UsageError("option " + quoted(option) + " needs at least one name");
                target = names;
            }),
        help);
    return *this;
}

CommandLine::CommandLine(std::string program, std::string usage)
    : program_(std::move(program)), usage_(std::move(usage))
{
}

OptionGroup& CommandLine::group(const std::string& caption)
{
    return groups_.emplace_back(caption);
}

void CommandLine::positional(const char* name, std::vector<std::string>& target, unsigned max,
                             const char* help)
{
    positionalDescription_.add_options()(name, po::value(&target), help);
    positionals_.add(name, static_cast<int>(max));
    positionalName_ = name;
}

std::string CommandLine::help() const
{
    std::ostringstream out;
    out << usage_;
    for (const OptionGroup& g : groups_)
        out << '\n' << g.description();
    po::options_description general("General", kLineLength, kLineLength / 2);
    general.add_options()("help", "this help (also -h)");
    out << '\n' << general;
    return out.str();
}

bool CommandLine::parse(int argc, const char* const argv[])
{
    po::options_description all;
    for (const OptionGroup& g : groups_)
        all.add(g.description());
    all.add(positionalDescription_);
    all.add_options()("help", "this help");
    std::vector<std::string> words;
    for (int i = 1; i < argc; ++i)
        words.emplace_back(std::strcmp(argv[i], "-h") == 0 ? "--help" : argv[i]);
    // Long options only: without short options a word such as "-2" is a value, never an option.
    const int style = po::command_line_style::allow_long | po::command_line_style::long_allow_adjacent |
                      po::command_line_style::long_allow_next;
    po::variables_map vm;
    try
    {
        requireValues(all, words);
        po::store(po::command_line_parser(words).options(all).positional(positionals_).style(style).run(),
                  vm);
    }
    catch (const po::too_many_positional_options_error&)
    {
        std::string extra;
        for (const std::string& w : words)
            if (w.rfind("--", 0) != 0)
                extra = w;
        throw UsageError(positionalName_.empty()
                             ? "unexpected value '" + extra + "' (no option takes it; flags take no value)"
                             : "unexpected argument '" + extra + "'");
    }
    catch (const po::error& e)
    {
        throw UsageError(e.what());
    }
    if (vm.count("help"))
    {
        std::cout << help();
        return false;
    }
    for (const auto& [name, value] : vm)
        if (!value.defaulted())
            given_[name] = 1;
    try
    {
        po::notify(vm);
    }
    catch (const UsageError&)
    {
        throw;
    }
    catch (const po::error& e)
    {
        throw UsageError(e.what());
    }
    for (const auto& validate : checks_)
        validate();
    return true;
}

std::optional<int> CommandLine::parseOrExit(int argc, const char* const argv[])
{
    try
    {
        if (!parse(argc, argv))
            return 0;
        return std::nullopt;
    }
    catch (const std::invalid_argument& e)
    {
        std::cerr << program_ << ": " << e.what() << " (see --help)\n";
        return kUsageError;
    }
}

const std::vector<std::string>& worldKinds()
{
    static const std::vector<std::string> kinds{"paper-boxes", "forest", "office", "storeys"};
    return kinds;
}

void addWorldOptions(CommandLine& commandLine, WorldOptions& options, const std::vector<std::string>& worlds,
                     bool withChecker)
{
    const std::string worldHelp =
        "generated world: " + joined(worlds, ", ") + " (default " + options.world + ")";
    OptionGroup& g = commandLine.group("World");
    g.choice("world", options.world, worlds, worldHelp.c_str());
    addSeed(g, options.seed, "world seed (default 0)");
    g.text("map", options.map,
           "OctoMap file (.bt/.ot) instead of a generated world; needs --start and --goal");
    g.point("start", options.start, Range::closed(-kMaxCoordinate, kMaxCoordinate),
            "start x y z (m; default: the generated world's)");
    g.point("goal", options.goal, Range::closed(-kMaxCoordinate, kMaxCoordinate),
            "goal x y z (m; default: the generated world's)");
    g.number("radius", options.radius, Range::positive(kMaxRadius), "vehicle radius (m, default 0.3)");
    if (std::find(worlds.begin(), worlds.end(), "forest") != worlds.end())
        addForestDensity(g, options.forestDensity);
    if (withChecker)
        addChecker(g, options.checker, "collision checking: fcl or distance-field (default distance-field)");
    commandLine.check(
        [&options]
        {
            if (!options.map.empty() && (!options.start || !options.goal))
                throw UsageError("option '--map' needs '--start X Y Z' and '--goal X Y Z'");
            if (options.start && options.goal && (*options.start - *options.goal).norm() < 1e-6)
                throw UsageError(
                    "options '--start' and '--goal' give the same point: there is no path to plan");
        });
}

OptionGroup& addForestDensity(OptionGroup& group, double& density)
{
    return group.number("forest-density", density, Range::positive(1.0),
                        "forest pillars per m^2 (default 0.1875: 150 in 40 x 20 m)");
}

OptionGroup& addSeed(OptionGroup& group, std::uint64_t& seed, const char* help)
{
    return group.integer("seed", seed, 0, std::numeric_limits<std::uint64_t>::max(), help);
}

World loadWorld(const WorldOptions& options, double resolution)
{
    if (options.map.empty())
    {
        World w = options.world == "forest"
                      ? makeForest(options.seed, resolution, options.radius, options.forestDensity)
                      : makeWorld(options.world, options.seed, resolution, options.radius);
        if (options.start)
            w.start = *options.start;
        if (options.goal)
            w.goal = *options.goal;
        if ((w.start - w.goal).norm() < 1e-6)
            throw std::invalid_argument(
                "the start and the goal are the same point: there is no path to plan");
        return w;
    }
    World w;
    w.name = options.map;
    w.tree = loadOctoMap(options.map);
    double x0, y0, z0, x1, y1, z1;
    w.tree->getMetricMin(x0, y0, z0);
    w.tree->getMetricMax(x1, y1, z1);
    w.lower = Eigen::Vector3d(x0, y0, z0);
    w.upper = Eigen::Vector3d(x1, y1, z1);
    w.start = *options.start;
    w.goal = *options.goal;
    return w;
}

OptionGroup& addChecker(OptionGroup& group, std::string& checker, const char* help)
{
    return group.choice("checker", checker, {"fcl", "distance-field"}, help);
}

OptionGroup& addPlanTime(OptionGroup& group, double& seconds, double max, const char* help)
{
    return group.number("plan-time", seconds, Range::positive(max), help);
}

OptionGroup& addSmoothTime(OptionGroup& group, double& seconds, double max, const char* help)
{
    return group.number("smooth-time", seconds, Range::nonNegative(max), help);
}

OptionGroup& addInstances(OptionGroup& group, unsigned& instances, const char* help)
{
    return group.integer("instances", instances, 1, 64, help);
}

OptionGroup& addWorlds(OptionGroup& group, unsigned& worlds, const char* help)
{
    return group.integer("worlds", worlds, 1, 100000, help);
}

OptionGroup& addFirstSeed(OptionGroup& group, unsigned& seed, const char* help)
{
    return group.integer("first-seed", seed, 0, std::numeric_limits<unsigned>::max() - 100000u, help);
}

OptionGroup& addKinds(OptionGroup& group, std::vector<std::string>& kinds, const char* help)
{
    return group.list("kinds", kinds, worldKinds(), help);
}

OptionGroup& addResolution(OptionGroup& group, double& resolution, const char* help)
{
    return group.number("resolution", resolution, Range::closed(0.02, 1.0), help);
}

OptionGroup& addClock(OptionGroup& group, std::string& clock, const char* help)
{
    return group.choice("clock", clock, {"thread_cpu", "cpu", "wall", "deterministic"}, help);
}

OptionGroup& addOut(OptionGroup& group, std::string& file, const char* help, const char* valueName)
{
    return group.text("out", file, help, valueName);
}

} // namespace ompl_mav::cli
