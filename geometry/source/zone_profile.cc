#include <shearzone/geometry/zone_profile.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shearzone::geometry
{
  ZoneOnInterface
  measure_zone_on_interface(const SplitCylinder &geom,
                            const std::vector<std::pair<double, double>> &rates,
                            const std::vector<std::pair<double, double>> &values,
                            const double wall_speed)
  {
    if (rates.empty())
      throw std::invalid_argument("measure_zone_on_interface: no samples");
    ZoneOnInterface m;

    // The centre line: the first sign change of u along the interface.
    std::optional<std::size_t> crossing;
    for (std::size_t i = 0; i + 1 < values.size(); ++i)
      {
        const auto [s0, u0] = values[i];
        const auto [s1, u1] = values[i + 1];
        if ((u0 < 0.) != (u1 < 0.) && s1 > s0)
          {
            const double s = s0 + (s1 - s0) * (-u0) / (u1 - u0);
            m.zero_crossing = geom.interface_point(s);
            const auto a = geom.angles_from_point(*m.zero_crossing);
            m.centre_phi1 = a[0];
            m.centre_phi2 = a[1];
            crossing = i;
            break;
          }
      }

    // The largest shear rate of the zone: searched where the zone crosses
    // the interface, the samples around the centre line over which u is
    // still in transition (|u| < 0.45 V), so that the high shear rate of
    // the fan at a cut point near an end of the interface is not taken for
    // the refraction point.
    std::size_t lo = 0, hi = rates.size() - 1;
    if (crossing && values.size() == rates.size())
      {
        lo = *crossing;
        hi = *crossing + 1;
        while (lo > 0 && std::abs(values[lo - 1].second) < 0.45 * wall_speed)
          --lo;
        while (hi + 1 < values.size() &&
               std::abs(values[hi + 1].second) < 0.45 * wall_speed)
          ++hi;
      }
    const std::size_t k =
      std::max_element(rates.begin() + lo, rates.begin() + hi + 1,
                       [](const auto &a, const auto &b) {
                         return a.second < b.second;
                       }) -
      rates.begin();
    double s_peak = rates[k].first;
    m.max_shear_rate = rates[k].second;
    if (k > 0 && k + 1 < rates.size())
      {
        // vertex of the parabola through the maximum and its neighbours
        const double x0 = rates[k - 1].first, x1 = rates[k].first,
                     x2 = rates[k + 1].first;
        const double y0 = rates[k - 1].second, y1 = rates[k].second,
                     y2 = rates[k + 1].second;
        const double d1 = (y1 - y0) / (x1 - x0), d2 = (y2 - y1) / (x2 - x1);
        const double curv = (d2 - d1) / (x2 - x0);
        if (x1 > x0 && x2 > x1 && curv < 0.)
          s_peak = std::clamp(0.5 * (x0 + x1) - d1 / (2. * curv), x0, x2);
      }
    m.refraction_point = geom.interface_point(s_peak);
    const auto ang = geom.angles_from_point(m.refraction_point);
    m.phi1 = ang[0];
    m.phi2 = ang[1];
    return m;
  }
} // namespace shearzone::geometry
