#include <shearzone/particles/neighbours.h>

#include <algorithm>
#include <cmath>

namespace shearzone::particles
{
  namespace
  {
    /// Below this many spheres the loops run on one thread: the cost of
    /// starting a parallel region exceeds the work. The result is the same
    /// bits either way.
    constexpr std::size_t parallel_threshold = 1000;
  } // namespace

  namespace
  {
    /// The cell grid: n[d] cells of edge cs[d] along each direction.
    struct Grid
    {
      std::array<int, 3> n;
      std::array<double, 3> cs;

      Grid(const Box &box, const double cell)
      {
        for (int d = 0; d < 3; ++d)
          {
            n[d] = std::max(1, static_cast<int>(box.length[d] / cell));
            cs[d] = box.length[d] / n[d];
          }
      }
      int coord(const double x, const int d) const
      {
        const int c = static_cast<int>(std::floor(x / cs[d]));
        return std::min(n[d] - 1, std::max(0, c));
      }
      int index(const Vec3 &x) const
      {
        return (coord(x.z, 2) * n[1] + coord(x.y, 1)) * n[0] + coord(x.x, 0);
      }
      std::size_t size() const
      {
        return static_cast<std::size_t>(n[0]) * n[1] * n[2];
      }
    };

    /// Counting sort of the spheres by cell: items in cell c are
    /// items[first[c]] ... items[first[c+1]-1], in increasing index.
    void bin(const Grid &g, const std::vector<Vec3> &x,
             std::vector<std::uint32_t> &first,
             std::vector<std::uint32_t> &items,
             std::vector<std::uint32_t> &cell_of)
    {
      first.assign(g.size() + 1, 0);
      cell_of.resize(x.size());
      for (std::size_t i = 0; i < x.size(); ++i)
        {
          cell_of[i] = g.index(x[i]);
          ++first[cell_of[i] + 1];
        }
      for (std::size_t c = 0; c < g.size(); ++c)
        first[c + 1] += first[c];
      std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
      items.resize(x.size());
      for (std::size_t i = 0; i < x.size(); ++i)
        items[fill[cell_of[i]]++] = i;
    }

    /// The cells that can hold neighbours of the spheres of cell (cx, cy,
    /// cz), sorted and without repetition. Across a Lees-Edwards boundary
    /// the x range is shifted by the offset and widened by one cell on
    /// each side.
    void neighbour_cells(const Box &box, const Grid &g, const int cx,
                         const int cy, const int cz, std::vector<int> &out)
    {
      out.clear();
      for (int dz = -1; dz <= 1; ++dz)
        {
          int z = cz + dz;
          if (z < 0 || z >= g.n[2])
            {
              if (!box.periodic[2])
                continue;
              z = (z + g.n[2]) % g.n[2];
            }
          for (int dy = -1; dy <= 1; ++dy)
            {
              int y = cy + dy, cross = 0;
              if (y < 0 || y >= g.n[1])
                {
                  if (!box.periodic[1])
                    continue;
                  cross = y < 0 ? -1 : 1;
                  y = (y + g.n[1]) % g.n[1];
                }
              int base = cx, w = 1;
              if (cross != 0 && box.lees_edwards)
                {
                  const int s = static_cast<int>(box.offset / g.cs[0]);
                  base = cross > 0 ? cx - s : cx + s;
                  w = 2;
                }
              for (int dx = -w; dx <= w; ++dx)
                {
                  int x = base + dx;
                  if (x < 0 || x >= g.n[0])
                    {
                      if (!box.periodic[0])
                        continue;
                      x = ((x % g.n[0]) + g.n[0]) % g.n[0];
                    }
                  out.push_back((z * g.n[1] + y) * g.n[0] + x);
                }
            }
        }
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
    }
  } // namespace

  void NeighbourList::build(const Box &box, const std::vector<Vec3> &x,
                            const std::vector<double> &radius,
                            const std::vector<std::uint32_t> &frozen,
                            const double skin)
  {
    const std::size_t n = x.size();
    double rmax = 0.;
    for (const double r : radius)
      rmax = std::max(rmax, r);
    const Grid g(box, 2. * rmax + skin);
    std::vector<std::uint32_t> first, items, cell_of;
    bin(g, x, first, items, cell_of);

    // neighbour cells of every cell, compressed rows
    std::vector<std::uint32_t> nc_start(g.size() + 1, 0);
    std::vector<int> nc, tmp;
    for (int cz = 0; cz < g.n[2]; ++cz)
      for (int cy = 0; cy < g.n[1]; ++cy)
        for (int cx = 0; cx < g.n[0]; ++cx)
          {
            neighbour_cells(box, g, cx, cy, cz, tmp);
            nc.insert(nc.end(), tmp.begin(), tmp.end());
            nc_start[(cz * g.n[1] + cy) * g.n[0] + cx + 1] = nc.size();
          }

    const auto scan = [&](const std::size_t i, std::uint32_t *row) {
      std::uint32_t count = 0;
      const std::uint32_t c = cell_of[i];
      const double ri = radius[i];
      for (std::uint32_t q = nc_start[c]; q < nc_start[c + 1]; ++q)
        {
          const int cell = nc[q];
          for (std::uint32_t a = first[cell]; a < first[cell + 1]; ++a)
            {
              const std::uint32_t jj = items[a];
              if (jj <= i || (frozen[i] && frozen[jj]))
                continue;
              int ny;
              const Vec3 d = box.separation(x[i], x[jj], ny);
              const double cut = ri + radius[jj] + skin;
              if (dot(d, d) < cut * cut)
                {
                  if (row)
                    row[count] = jj;
                  ++count;
                }
            }
        }
      return count;
    };

    start.assign(n + 1, 0);
#pragma omp parallel for schedule(dynamic, 256) if (n > parallel_threshold)
    for (std::size_t i = 0; i < n; ++i)
      start[i + 1] = scan(i, nullptr);
    for (std::size_t i = 0; i < n; ++i)
      start[i + 1] += start[i];
    j.resize(start[n]);
#pragma omp parallel for schedule(dynamic, 256) if (n > parallel_threshold)
    for (std::size_t i = 0; i < n; ++i)
      scan(i, j.data() + start[i]);
    build_reverse(n);
  }

  void NeighbourList::build_reverse(const std::size_t n)
  {
    rstart.assign(n + 1, 0);
    for (const auto jj : j)
      ++rstart[jj + 1];
    for (std::size_t i = 0; i < n; ++i)
      rstart[i + 1] += rstart[i];
    std::vector<std::uint32_t> fill(rstart.begin(), rstart.end() - 1);
    rk.resize(j.size());
    for (std::size_t k = 0; k < j.size(); ++k)
      rk[fill[j[k]]++] = k;
    owner.resize(j.size());
    for (std::size_t i = 0; i < n; ++i)
      std::fill(owner.begin() + start[i], owner.begin() + start[i + 1],
                static_cast<std::uint32_t>(i));
  }

  std::vector<std::pair<std::uint32_t, std::uint32_t>>
  brute_force_pairs(const Box &box, const std::vector<Vec3> &x,
                    const std::vector<double> &radius,
                    const std::vector<std::uint32_t> &frozen,
                    const double skin)
  {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (std::uint32_t i = 0; i < x.size(); ++i)
      for (std::uint32_t jj = i + 1; jj < x.size(); ++jj)
        {
          if (frozen[i] && frozen[jj])
            continue;
          // nearest image by trying every image shift (independent of
          // Box::separation)
          double best = 1e300;
          for (int ky = -1; ky <= 1; ++ky)
            {
              if (ky != 0 && !box.periodic[1])
                continue;
              for (int kx = -2; kx <= 2; ++kx)
                {
                  if (kx != 0 && !box.periodic[0])
                    continue;
                  for (int kz = -1; kz <= 1; ++kz)
                    {
                      if (kz != 0 && !box.periodic[2])
                        continue;
                      Vec3 img = x[jj];
                      img.y += ky * box.length.y;
                      if (box.lees_edwards)
                        img.x += ky * box.offset;
                      img.x += kx * box.length.x;
                      img.z += kz * box.length.z;
                      const Vec3 d = x[i] - img;
                      best = std::min(best, dot(d, d));
                    }
                }
            }
          const double cut = radius[i] + radius[jj] + skin;
          if (best < cut * cut)
            pairs.emplace_back(i, jj);
        }
    return pairs;
  }

  std::vector<std::uint32_t> spatial_order(const Box &box,
                                           const std::vector<Vec3> &x,
                                           const double cell_size)
  {
    const Grid g(box, cell_size);
    std::vector<std::uint32_t> first, items, cell_of;
    bin(g, x, first, items, cell_of);
    return items;
  }
} // namespace shearzone::particles
