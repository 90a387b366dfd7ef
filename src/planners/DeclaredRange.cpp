#include <ompl_mav/planners/DeclaredRange.h>
#include <ompl_mav/util/Arguments.h>

#include <ompl/util/Console.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

namespace ompl_mav
{

std::optional<DeclaredRange> parseDeclaredRange(const std::string& suggestion)
{
    std::vector<double> parts;
    std::size_t begin = 0;
    while (begin <= suggestion.size())
    {
        const std::size_t end = std::min(suggestion.find(':', begin), suggestion.size());
        const std::string part = suggestion.substr(begin, end - begin);
        char* stop = nullptr;
        const double x = std::strtod(part.c_str(), &stop);
        if (part.empty() || stop != part.c_str() + part.size())
            return std::nullopt;
        parts.push_back(x);
        begin = end + 1;
    }
    if (parts.size() != 2 && parts.size() != 3)
        return std::nullopt;
    return DeclaredRange{parts.front(), parts.back()};
}

void requireDeclaredRange(const ompl::base::Planner& planner, const std::string& name, double value)
{
    const auto& declared = planner.params().getParams();
    const auto it = declared.find(name);
    if (it == declared.end())
        return;
    const std::optional<DeclaredRange> range = parseDeclaredRange(it->second->getRangeSuggestion());
    if (range)
        args::requireInRange(planner.getName(), name, value, range->lo, range->hi);
}

namespace
{
/** A parameter whose setValue() never throws: see guardParameters(). */
class GuardedParam : public ompl::base::GenericParam
{
public:
    explicit GuardedParam(ompl::base::GenericParamPtr inner)
        : GenericParam(inner->getName()), inner_(std::move(inner))
    {
        setRangeSuggestion(inner_->getRangeSuggestion());
    }
    bool setValue(const std::string& value) override
    {
        try
        {
            return inner_->setValue(value);
        }
        catch (const std::exception& e)
        {
            OMPL_WARN("Invalid value '%s' for parameter '%s': %s", value.c_str(), name_.c_str(), e.what());
            return false;
        }
    }
    std::string getValue() const override { return inner_->getValue(); }

private:
    ompl::base::GenericParamPtr inner_;
};
} // namespace

void guardParameters(ompl::base::ParamSet& params)
{
    std::vector<ompl::base::GenericParamPtr> wrap;
    for (const auto& [name, param] : params.getParams())
        if (!std::dynamic_pointer_cast<GuardedParam>(param))
            wrap.push_back(param);
    for (const auto& param : wrap)
        params.add(std::make_shared<GuardedParam>(param));
}

} // namespace ompl_mav
