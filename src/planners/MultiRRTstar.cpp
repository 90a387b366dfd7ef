#include <ompl_mav/planners/AdaptiveRRTstar.h>
#include <ompl_mav/planners/DeclaredRange.h>
#include <ompl_mav/planners/MultiRRTstar.h>

#include <ompl/base/GenericParam.h>

#include <memory>
#include <string>
#include <utility>

namespace ob = ompl::base;

namespace ompl_mav
{
namespace
{
// One of AdaptiveRRTstar's parameters declared on a MultiRRTstar: the prototype's parameter parses and
// checks the value (and keeps it, to report before instances exist), and its canonical text goes to every
// instance through ParallelPlan::setInstanceParameter.
class ForwardedParam : public ob::GenericParam
{
public:
    ForwardedParam(MultiRRTstar& owner, ob::GenericParamPtr prototype)
        : ob::GenericParam(prototype->getName()), owner_(owner), prototype_(std::move(prototype))
    {
        setRangeSuggestion(prototype_->getRangeSuggestion());
    }

    bool setValue(const std::string& value) override
    {
        if (!prototype_->setValue(value))
            return false;
        owner_.setInstanceParameter(name_, prototype_->getValue());
        set_ = true;
        return true;
    }

    std::string getValue() const override
    {
        // Until a value is set, what the instances use once they exist.
        std::string text;
        if (!set_ && !owner_.instances().empty() &&
            owner_.instances().front()->params().getParam(name_, text))
            return text;
        return prototype_->getValue();
    }

private:
    MultiRRTstar& owner_;
    ob::GenericParamPtr prototype_;
    bool set_{false};
};
} // namespace

MultiRRTstar::MultiRRTstar(const ob::SpaceInformationPtr& si, unsigned n)
    : ParallelPlan(
          si,
          [](const ob::SpaceInformationPtr& s) -> ob::PlannerPtr
          { return std::make_shared<AdaptiveRRTstar>(s); },
          n),
      prototype_(AdaptiveRRTstar::parameterPrototype(si))
{
    setName("MultiRRTstar");
    // AdaptiveRRTstar allocates its samplers (and draws its seeds) in setup(), which runs in order.
    setSerialWarmUp(false);
    for (const auto& [name, param] : prototype_->params().getParams())
        params().add(std::make_shared<ForwardedParam>(*this, param));
    guardParameters(params());
}

} // namespace ompl_mav
