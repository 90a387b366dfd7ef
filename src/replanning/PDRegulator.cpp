#include <ompl_mav/replanning/PDRegulator.h>
#include <ompl_mav/util/Arguments.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ompl_mav
{

namespace
{
void requireNonNegative(double value, const char* name)
{
    args::requireNonNegative("PDRegulator", std::string("gain ") + name, value);
}
/** (an infinite limit is no limit) */
void requirePositive(double value, const char* name)
{
    if (!(value > 0.0))
        args::fail("PDRegulator", std::string("limit ") + name, "> 0", value);
}
} // namespace

PDRegulator::PDRegulator(const PDRegulatorGains& gains) : gains_(gains)
{
    requireNonNegative(gains.horizontalKp, "horizontalKp");
    requireNonNegative(gains.horizontalKd, "horizontalKd");
    requireNonNegative(gains.verticalKp, "verticalKp");
    requireNonNegative(gains.verticalKd, "verticalKd");
    requireNonNegative(gains.yawKp, "yawKp");
    requireNonNegative(gains.yawKd, "yawKd");
    requireNonNegative(gains.accelerationLead, "accelerationLead");
    requirePositive(gains.horizontalMaxSpeed, "horizontalMaxSpeed");
    requirePositive(gains.verticalMaxSpeed, "verticalMaxSpeed");
    requirePositive(gains.maxYawRate, "maxYawRate");
}

double PDRegulator::angleDifference(double a, double b)
{
    constexpr double kTwoPi = 2.0 * kPi;
    double d = std::fmod(a - b, kTwoPi);
    if (d > 0.5 * kTwoPi)
        d -= kTwoPi;
    else if (d <= -0.5 * kTwoPi)
        d += kTwoPi;
    return d;
}

VelocityCommand PDRegulator::compute(const RegulatorOdometry& desired, const RegulatorOdometry& actual) const
{
    const PDRegulatorGains& g = gains_;
    const double ff = g.feedForward ? 1.0 : 0.0;
    const Eigen::Vector3d e = desired.position - actual.position;
    const Eigen::Vector3d de = desired.velocity - actual.velocity;
    const Eigen::Vector3d forward = desired.velocity + g.accelerationLead * desired.acceleration;

    VelocityCommand cmd;
    Eigen::Vector2d h = ff * forward.head<2>() + g.horizontalKp * e.head<2>() + g.horizontalKd * de.head<2>();
    const double hn = h.norm();
    if (hn > g.horizontalMaxSpeed)
        h *= g.horizontalMaxSpeed / hn;
    cmd.velocity.head<2>() = h;
    const double z = ff * forward.z() + g.verticalKp * e.z() + g.verticalKd * de.z();
    cmd.velocity.z() = std::clamp(z, -g.verticalMaxSpeed, g.verticalMaxSpeed);

    const double yaw = ff * desired.yawRate + g.yawKp * angleDifference(desired.yaw, actual.yaw) +
                       g.yawKd * (desired.yawRate - actual.yawRate);
    cmd.yawRate = std::clamp(yaw, -g.maxYawRate, g.maxYawRate);
    return cmd;
}

} // namespace ompl_mav
