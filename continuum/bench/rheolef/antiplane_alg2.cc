// Unregularised antiplane shear of a split cylinder by the augmented
// Lagrangian method ALG2, in Rheolef: the second peer of shearzone's
// continuum solver (see ../README.md).  The structure follows Rheolef's
// Mossolov-flow examples (mosolov_augmented_lagrangian*.icc).
//
// Problem, in terms of w = u / V (so that the wall values are +-1/2):
//   minimise  int mu(x) |grad w| dA,  w = +1/2 on the wall y > 0, -1/2 on y < 0,
// on the disk of radius R; the dissipation is p V times the minimum.  The
// interface is the chord through offset*n with direction t = (sin a, cos a),
// n = (cos a, -sin a); material 1 (mu1) is the side holding A = (-R, 0).
//
// ALG2, with gamma the auxiliary gradient and sigma the multiplier
// (both P0 vectors, w P1):
//   L_r(w, gamma, sigma) = int mu |gamma| + sigma.(grad w - gamma)
//                          + r/2 |grad w - gamma|^2
//   1. w     = argmin L_r(., gamma, sigma):  r (grad w, grad v) = (r gamma - sigma, grad v)
//   2. gamma = argmin L_r(w, ., sigma):      gamma = max(0, 1 - mu/|q|) q / r,  q = sigma + r grad w
//   3. sigma += r (grad w - gamma)
// The residual is the L2 norm of grad w - gamma (the constraint), relative
// to the L2 norm of grad w, together with the relative change of w;
// iterations stop when both fall below -tol, or after -iterations.
//
// The mesh (gmsh, then Rheolef's msh2geo) has the arcs of the wall between
// A, B and the chord ends, and the chord, as mesh lines; size -h.
//
// Usage: antiplane_alg2 -out DIR [options]
//   -alpha deg [30] -offset c [0] -mu1 [0.1] -mu2 [0.37] -R [1] -V [0.01]
//   -p [1000] -h mesh size [0.05] -r augmentation parameter [0.01]
//   -iterations max [1000] -tol [1e-3] -allow-unconverged 0|1 [0]
// Writes DIR/solution.txt and DIR/peer.json through temporary names.  If the
// tolerance is not reached within -iterations it exits with status 1 and
// writes nothing, unless -allow-unconverged 1 (then peer.json says
// "converged": false).
#include "rheolef.h"
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <vector>
using namespace rheolef;
using namespace std;

namespace
{
  double wall_time()
  {
    using clock = std::chrono::steady_clock;
    return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
  }

  struct Options
  {
    double alpha = 30, offset = 0, mu1 = 0.1, mu2 = 0.37, R = 1, V = 0.01,
           p = 1000, h = 0.05, r = 0.01, tol = 1e-3;
    long iterations = 1000;
    bool allow_unconverged = false;
    string out;
  };

  [[noreturn]] void fail(const string &msg, int code = 1)
  {
    cerr << "antiplane_alg2: " << msg << endl;
    exit(code);
  }

  Options parse(int argc, char **argv)
  {
    Options o;
    for (int i = 1; i < argc; i += 2)
      {
        const string k = argv[i];
        if (i + 1 >= argc)
          fail("option " + k + " needs a value", 2);
        const string v = argv[i + 1];
        char *end = nullptr;
        const double x = strtod(v.c_str(), &end);
        const bool numeric = end && *end == '\0';
        if (k == "-out")
          {
            o.out = v;
            continue;
          }
        if (!numeric)
          fail("option " + k + ": not a number: " + v, 2);
        if (k == "-alpha") o.alpha = x;
        else if (k == "-offset") o.offset = x;
        else if (k == "-mu1") o.mu1 = x;
        else if (k == "-mu2") o.mu2 = x;
        else if (k == "-R") o.R = x;
        else if (k == "-V") o.V = x;
        else if (k == "-p") o.p = x;
        else if (k == "-h") o.h = x;
        else if (k == "-r") o.r = x;
        else if (k == "-tol") o.tol = x;
        else if (k == "-iterations") o.iterations = long(x);
        else if (k == "-allow-unconverged") o.allow_unconverged = x != 0;
        else fail("unknown option " + k, 2);
      }
    if (o.out.empty())
      fail("-out DIR is required", 2);
    if (!(std::abs(o.offset) < o.R) || !(o.h > 0) || !(o.mu1 > 0) ||
        !(o.mu2 > 0) || !(o.r > 0) || o.iterations < 1 || !(o.V > 0))
      fail("invalid options (need |offset| < R, h, mu1, mu2, r, V > 0, iterations >= 1)", 2);
    return o;
  }

  struct Scene
  {
    double R, c, tx, ty, nx, ny, side1;
    Scene(const Options &o) : R(o.R), c(o.offset)
    {
      const double a = o.alpha * M_PI / 180;
      tx = sin(a), ty = cos(a), nx = cos(a), ny = -sin(a);
      const double dA = -R * nx - c, dB = R * nx - c;
      side1 = (dA < 0 || (dA == 0 && dB > 0)) ? -1 : 1;
    }
    int material(double x, double y) const
    {
      return (x * nx + y * ny - c) * side1 > 0 ? 1 : 2;
    }
  };

  /// gmsh input: the wall split at A, B and the chord ends (each arc split
  /// once more so that every circle arc is below pi), and the chord.
  string gmsh_geometry(const Options &o, const Scene &sc)
  {
    const double hc = sqrt(o.R * o.R - o.offset * o.offset);
    const double px = sc.c * sc.nx + hc * sc.tx, py = sc.c * sc.ny + hc * sc.ty;
    const double mx = sc.c * sc.nx - hc * sc.tx, my = sc.c * sc.ny - hc * sc.ty;
    auto angle = [](double x, double y) {
      double th = atan2(y, x);
      if (th < 0) th += 2 * M_PI;
      if (th > 2 * M_PI - 1e-12) th = 0;
      return th;
    };
    const double thp = angle(px, py), thm = angle(mx, my);
    vector<double> br = {0, M_PI, thp, thm};
    sort(br.begin(), br.end());
    vector<double> b;
    for (double x : br)
      if (b.empty() || x - b.back() > 1e-12)
        b.push_back(x);
    if (b.size() > 1 && b.front() + 2 * M_PI - b.back() <= 1e-12)
      b.pop_back();
    ostringstream g;
    g << setprecision(17) << "lc = " << o.h << ";\n"
      << "Point(1) = {0, 0, 0, lc};\n";
    // breakpoints, then arc midpoints
    const size_t nb = b.size();
    for (size_t i = 0; i < nb; ++i)
      g << "Point(" << 10 + i << ") = {" << o.R * cos(b[i]) << ", " << o.R * sin(b[i]) << ", 0, lc};\n";
    for (size_t i = 0; i < nb; ++i)
      {
        const double e = (i + 1 < nb) ? b[i + 1] : b[0] + 2 * M_PI;
        const double m = 0.5 * (b[i] + e);
        g << "Point(" << 100 + i << ") = {" << o.R * cos(m) << ", " << o.R * sin(m) << ", 0, lc};\n";
      }
    auto index_of = [&](double th) {
      for (size_t i = 0; i < nb; ++i)
        if (std::abs(b[i] - th) <= 1e-12) return i;
      fail("internal: breakpoint not found");
    };
    const size_t ip = index_of(thp), im = index_of(thm);
    // arcs: curve 1000+2i from breakpoint i to midpoint i, 1001+2i midpoint to i+1
    vector<int> upper, lower;
    vector<int> side_p, side_m;   // arcs from ip to im (ccw), and from im to ip
    for (size_t i = 0; i < nb; ++i)
      {
        const size_t j = (i + 1) % nb;
        g << "Circle(" << 1000 + 2 * i << ") = {" << 10 + i << ", 1, " << 100 + i << "};\n"
          << "Circle(" << 1001 + 2 * i << ") = {" << 100 + i << ", 1, " << 10 + j << "};\n";
        const double e = (i + 1 < nb) ? b[i + 1] : b[0] + 2 * M_PI;
        const double m = 0.5 * (b[i] + e);
        auto &wall = (m < M_PI) ? upper : lower;
        wall.push_back(1000 + 2 * i);
        wall.push_back(1001 + 2 * i);
      }
    g << "Line(2000) = {" << 10 + im << ", " << 10 + ip << "};\n";
    auto collect = [&](size_t from, size_t to, vector<int> &loop) {
      for (size_t i = from; i != to; i = (i + 1) % nb)
        {
          loop.push_back(1000 + 2 * i);
          loop.push_back(1001 + 2 * i);
        }
    };
    collect(ip, im, side_p);
    collect(im, ip, side_m);
    side_p.push_back(2000);    // back from chord end - to chord end +
    side_m.push_back(-2000);
    auto list = [](const vector<int> &v) {
      ostringstream s;
      for (size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
      return s.str();
    };
    g << "Curve Loop(1) = {" << list(side_p) << "};\n"
      << "Curve Loop(2) = {" << list(side_m) << "};\n"
      << "Plane Surface(1) = {1};\nPlane Surface(2) = {2};\n"
      << "Physical Curve(\"upper\") = {" << list(upper) << "};\n"
      << "Physical Curve(\"lower\") = {" << list(lower) << "};\n"
      << "Physical Curve(\"interface\") = {2000};\n"
      // one physical surface: msh2geo 7.2 rejects two that share the chord
      // ("connectivity problem"); the materials are set from the geometry.
      << "Physical Surface(\"omega\") = {1, 2};\n";
    return g.str();
  }

  void run(const string &cmd)
  {
    if (system(cmd.c_str()) != 0)
      fail("command failed: " + cmd);
  }

  // gamma = max(0, 1 - mu/|q|) / r  (times q)
  struct Shrink
  {
    double r;
    Float operator()(const Float &qnorm, const Float &mu) const
    {
      return qnorm <= mu ? 0. : (1 - mu / qnorm) / r;
    }
  };

  void write_json_number(ostream &f, const char *key, double v, bool comma = true)
  {
    f << (comma ? ", " : "") << '"' << key << "\": ";
    if (std::isfinite(v)) f << v; else f << "null";
  }
} // namespace

int main(int argc, char **argv)
{
  // Rheolef's environment parses MPI options only; ours are read from argv.
  environment rheolef(argc, argv);
  const Options o = parse(argc, argv);
  const Scene sc(o);

  run("mkdir -p '" + o.out + "' && rm -f '" + o.out + "/solution.txt' '" + o.out + "/peer.json'");
  const double t_mesh = wall_time();
  const string base = o.out + "/.mesh";
  {
    ofstream f(base + ".geo_gmsh");
    f << gmsh_geometry(o, sc);
  }
  run("gmsh -2 -format msh2 -v 1 '" + base + ".geo_gmsh' -o '" + base + ".msh' > /dev/null"
      " && msh2geo '" + base + ".msh' > '" + base + ".geo'");
  const double mesh_seconds = wall_time() - t_mesh;

  const double t0 = wall_time();
  geo omega(base + ".geo");
  space Xh(omega, "P1");
  Xh.block("upper");
  Xh.block("lower");
  space Th(omega, "P0", "vector");
  space Ph(omega, "P0");
  trial w(Xh), sig(Th);
  test v(Xh), tau(Th);
  form a = integrate(dot(grad(w), grad(v)));
  form b = integrate(dot(grad(w), tau));
  integrate_option iopt;
  iopt.invert = true;
  form inv_mt = integrate(dot(sig, tau), iopt);
  form mt = integrate(dot(sig, tau));
  problem pa(a);
  integrate_option qopt;   // scalar integrals of P0 quantities
  qopt.set_order(1);

  const double mu1 = o.mu1, mu2 = o.mu2;
  auto mu_of = [&sc, mu1, mu2](const point &x) { return sc.material(x[0], x[1]) == 1 ? mu1 : mu2; };
  field mu_h = lazy_interpolate(Ph, mu_of);

  // initial w: harmonic with the wall values
  field wh(Xh, 0.);
  wh["upper"] = 0.5;
  wh["lower"] = -0.5;
  pa.solve(field(Xh, 0.), wh);
  field grad_wh = inv_mt * (b * wh);
  field gamma_h = grad_wh;
  field sigma_h(Th, 0.);

  // degrees of freedom of each element: the two components of the P0
  // vector fields and mu; the component layout is checked, not assumed.
  const size_t ne = omega.size();
  vector<size_t> comp_x(ne), comp_y(ne);
  vector<double> mu_e(ne);
  {
    auto unit_x = [](const point &) { return point(1., 0.); };
    field ex = lazy_interpolate(Th, unit_x);
    vector<size_t> idof;
    for (size_t e = 0; e < ne; ++e)
      {
        const geo_element &K = omega[e];
        Th.dis_idof(K, idof);
        if (idof.size() != 2)
          fail("internal: P0 vector element with " + to_string(idof.size()) + " dofs");
        const bool first_is_x = ex.dof(idof[0]) == 1. && ex.dof(idof[1]) == 0.;
        const bool first_is_y = ex.dof(idof[0]) == 0. && ex.dof(idof[1]) == 1.;
        if (!first_is_x && !first_is_y)
          fail("internal: unexpected layout of P0 vector dofs");
        comp_x[e] = first_is_x ? idof[0] : idof[1];
        comp_y[e] = first_is_x ? idof[1] : idof[0];
        Ph.dis_idof(K, idof);
        mu_e[e] = mu_h.dof(idof[0]);
      }
  }
  const double r = o.r;
  Shrink shrink{r};
  long k = 0;
  double residual = NAN, change = NAN;
  bool converged = false;
  for (k = 1; k <= o.iterations; ++k)
    {
      // 1. w-step: r (grad w, grad v) = (r gamma - sigma, grad v) = b^T (r gamma - sigma)
      field zeta = r * gamma_h - sigma_h;
      field rhs = (1 / r) * b.trans_mult(zeta);
      field w_old = wh;
      pa.solve(rhs, wh);
      grad_wh = inv_mt * (b * wh);
      // 2. gamma-step
      // (element by element on the degrees of freedom; the same as
      // lazy_interpolate(Th, compose(shrink, norm(q), mu_h) * q), 6x faster)
      for (size_t e = 0; e < ne; ++e)
        {
          const size_t ix = comp_x[e], iy = comp_y[e];
          const double qx = sigma_h.dof(ix) + r * grad_wh.dof(ix);
          const double qy = sigma_h.dof(iy) + r * grad_wh.dof(iy);
          const double f = shrink(std::hypot(qx, qy), mu_e[e]);
          gamma_h.dof(ix) = f * qx;
          gamma_h.dof(iy) = f * qy;
        }
      // 3. multiplier
      field delta = grad_wh - gamma_h;
      sigma_h += r * delta;
      const double gnorm = sqrt(dual(grad_wh, mt * grad_wh));
      residual = sqrt(dual(delta, mt * delta)) / gnorm;
      field dgrad = grad_wh - inv_mt * (b * w_old);
      change = sqrt(dual(dgrad, mt * dgrad)) / gnorm;
      if (!std::isfinite(residual) || !std::isfinite(change))
        fail("NaN in ALG2 at iteration " + to_string(k));
      if (residual <= o.tol && change <= o.tol)
        {
          converged = true;
          break;
        }
    }
  if (k > o.iterations) k = o.iterations;
  const double solve_seconds = wall_time() - t0;

  if (!converged && !o.allow_unconverged)
    fail("no convergence in " + to_string(k) + " ALG2 iterations: residual " +
         to_string(residual) + ", change " + to_string(change) + " > tol " + to_string(o.tol));

  // dissipation of the P1 field, p V int mu |grad w|
  const double dissipation = o.p * o.V * integrate(omega, mu_h * norm(grad(wh)), qopt);

  // solution.txt: P1 dofs are the vertices
  const size_t ndof = Xh.ndof();
  {
    ofstream f(o.out + "/.solution.txt.tmp");
    f << setprecision(17) << "# shearzone P1 solution 1\nvertices " << ndof << "\n";
    for (size_t i = 0; i < ndof; ++i)
      {
        const point &x = Xh.xdof(i);
        f << x[0] << " " << x[1] << " " << o.V * wh.dof(i) << "\n";
      }
    f << "triangles " << ne << "\n";
    vector<size_t> idof;
    for (size_t e = 0; e < ne; ++e)
      {
        const geo_element &K = omega[e];
        Xh.dis_idof(K, idof);
        if (idof.size() != 3)
          fail("internal: element with " + to_string(idof.size()) + " dofs");
        const point &x0 = Xh.xdof(idof[0]), &x1 = Xh.xdof(idof[1]), &x2 = Xh.xdof(idof[2]);
        const int m = sc.material((x0[0] + x1[0] + x2[0]) / 3, (x0[1] + x1[1] + x2[1]) / 3);
        f << idof[0] << " " << idof[1] << " " << idof[2] << " " << m << "\n";
      }
    if (!f) fail("cannot write " + o.out + "/.solution.txt.tmp");
  }
  {
    ofstream f(o.out + "/.peer.json.tmp");
    f << setprecision(17) << "{\"peer\": \"rheolef-alg2\"";
    write_json_number(f, "solve_seconds", solve_seconds);
    write_json_number(f, "mesh_seconds", mesh_seconds);
    f << ", \"iterations\": " << k << ", \"vertices\": " << ndof << ", \"triangles\": " << ne
      << ", \"converged\": " << (converged ? "true" : "false");
    write_json_number(f, "residual", residual);
    write_json_number(f, "change", change);
    write_json_number(f, "dissipation", dissipation);
    f << ", \"parameters\": {";
    write_json_number(f, "alpha", o.alpha, false);
    write_json_number(f, "offset", o.offset);
    write_json_number(f, "mu1", o.mu1);
    write_json_number(f, "mu2", o.mu2);
    write_json_number(f, "R", o.R);
    write_json_number(f, "V", o.V);
    write_json_number(f, "p", o.p);
    write_json_number(f, "h", o.h);
    write_json_number(f, "r", o.r);
    write_json_number(f, "tol", o.tol);
    f << ", \"iterations\": " << o.iterations
      << ", \"allow_unconverged\": " << (o.allow_unconverged ? "true" : "false") << "}}\n";
    if (!f) fail("cannot write " + o.out + "/.peer.json.tmp");
  }
  if (rename((o.out + "/.solution.txt.tmp").c_str(), (o.out + "/solution.txt").c_str()) != 0 ||
      rename((o.out + "/.peer.json.tmp").c_str(), (o.out + "/peer.json").c_str()) != 0)
    fail("cannot rename the output files in " + o.out);
  cout << "rheolef-alg2: " << ndof << " vertices, " << k << " iterations, residual "
       << residual << ", change " << change << ", " << solve_seconds << " s"
       << (converged ? "" : " (not converged)") << endl;
  return 0;
}
