#include <shearzone/particles/particles.h>

#include <cmath>

namespace shearzone::particles
{
  void Particles::add(const Vec3 &position, const double r,
                      const double density, const unsigned int material_index,
                      const unsigned int group_index, const Vec3 &velocity)
  {
    const double m = density * 4. / 3. * M_PI * r * r * r;
    id.push_back(x.size());
    x.push_back(position);
    v.push_back(velocity);
    w.push_back(Vec3());
    f.push_back(Vec3());
    t.push_back(Vec3());
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(group_index == 0 ? 1. / m : 0.);
    inv_inertia.push_back(group_index == 0 ? 1. / (0.4 * m * r * r) : 0.);
    material.push_back(material_index);
    group.push_back(group_index);
  }

  namespace
  {
    template <typename T>
    void apply(std::vector<T> &a, const std::vector<std::uint32_t> &order)
    {
      std::vector<T> b(a.size());
      for (std::size_t i = 0; i < order.size(); ++i)
        b[i] = a[order[i]];
      a.swap(b);
    }
  } // namespace

  void Particles::permute(const std::vector<std::uint32_t> &order)
  {
    apply(x, order);
    apply(v, order);
    apply(w, order);
    apply(f, order);
    apply(t, order);
    apply(radius, order);
    apply(mass, order);
    apply(inv_mass, order);
    apply(inv_inertia, order);
    apply(material, order);
    apply(group, order);
    apply(id, order);
  }

  std::size_t Particles::n_free() const
  {
    std::size_t n = 0;
    for (const auto g : group)
      n += g == 0;
    return n;
  }

  std::vector<double> uniform_radii(const std::size_t n, const double r_min,
                                    const double ratio,
                                    const std::uint64_t seed)
  {
    std::mt19937_64 rng(seed);
    std::vector<double> r(n);
    // from the raw 53 bits, so that the draw does not depend on the
    // standard library's distribution implementation
    for (auto &ri : r)
      ri = r_min * (1. + (ratio - 1.) * ((rng() >> 11) * 0x1.0p-53));
    return r;
  }
} // namespace shearzone::particles
