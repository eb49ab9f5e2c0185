// Generates the data blocks of demo/typsec.ax: the 2-DOF plunge/pitch typical
// section of Hodges and Pierce with exact Theodorsen aerodynamics.
//
// Model (per inch of span, inch-lbf-second): semichord b = 30 in, elastic axis
// a = -1/5, centre of gravity x_theta = 1/10 aft of it, mass ratio mu = 20 at
// sea-level density, r^2 = 6/25, omega_h/omega_theta = 2/5, omega_theta = 2 pi 10.
// Coordinates q = [h (down), theta (nose up)].
//
// Equations of motion  m h'' + S theta'' + k_h h = -L,  S h'' + I theta'' + k_t theta = M_ea,
// with Theodorsen's lift and moment (circulatory part weighted by C(k)). Divided
// by the dynamic pressure rho U^2/2 and written with p = s/U (reference length 1,
// as the project's convention), the generalized force is dpress Q(p) q with
//   Q11 = -2 pi b^2 p^2 - 4 pi b C p
//   Q12 = -2 pi b^2 (p - a b p^2) - 4 pi b C (1 + b (1/2 - a) p)
//   Q21 =  2 pi a b^3 p^2 + 4 pi b^2 (a + 1/2) C p
//   Q22 = -2 pi b^3 (1/2 - a) p - 2 pi b^4 (1/8 + a^2) p^2 + 4 pi b^2 (a + 1/2) C (1 + b (1/2 - a) p)
// and, at p = i k/b, C(k) = H1(k) / (H1(k) + i H0(k)) with H_n = J_n - i Y_n
// (Hankel functions of the second kind); C(0) = 1.
//
// Usage: typsec_data > blocks.txt   (prints mass, stif and 25 genforce blocks)
#include <cmath>
#include <complex>
#include <cstdio>

using cplx = std::complex<double>;

static cplx theodorsen(double k) {
  if (k == 0.0) return 1.0;
  cplx h0(std::cyl_bessel_j(0.0, k), -std::cyl_neumann(0.0, k));
  cplx h1(std::cyl_bessel_j(1.0, k), -std::cyl_neumann(1.0, k));
  return h1 / (h1 + cplx(0.0, 1.0) * h0);
}

static void printReal(const char* block, const char* mid, const double m[4]) {
  std::printf("%s {{\n%%%%MatrixMarket matrix array real general\n%% mid: %s\n2 2\n", block, mid);
  for (int i = 0; i < 4; ++i) std::printf("%.17g\n", m[i]);
  std::printf("}}\n");
}

int main() {
  const double pi = 3.14159265358979323846;
  const double b = 30.0, a = -0.2, xt = 0.1, mu = 20.0, r2 = 6.0 / 25.0;
  const double rho = 1.146264e-7;  // U.S. 1976 sea level, lbf s^2/in^4
  const double wt = 2.0 * pi * 10.0, wh = 0.4 * wt;
  const double m = mu * pi * rho * b * b;
  const double S = m * xt * b, I = m * r2 * b * b;
  const double mass[4] = {m, S, S, I};  // column-major
  const double stif[4] = {m * wh * wh, 0.0, 0.0, I * wt * wt};
  printReal("typsec_mass", "mass", mass);
  printReal("typsec_stif", "stif", stif);
  for (int j = 0; j <= 24; ++j) {
    const double k = j / 12.0;  // nondimensional reduced frequency, 0 to 2
    const double rfi = k / b;   // project convention: omega / vtas, 1/in
    const cplx p(0.0, rfi), C = theodorsen(k);
    const cplx q11 = -2.0 * pi * b * b * p * p - 4.0 * pi * b * C * p;
    const cplx q12 = -2.0 * pi * b * b * (p - a * b * p * p) - 4.0 * pi * b * C * (1.0 + b * (0.5 - a) * p);
    const cplx q21 = 2.0 * pi * a * b * b * b * p * p + 4.0 * pi * b * b * (a + 0.5) * C * p;
    const cplx q22 = -2.0 * pi * b * b * b * (0.5 - a) * p - 2.0 * pi * std::pow(b, 4) * (0.125 + a * a) * p * p +
                     4.0 * pi * b * b * (a + 0.5) * C * (1.0 + b * (0.5 - a) * p);
    const cplx q[4] = {q11, q21, q12, q22};
    std::printf("typsec_gaf%02d {{\n%%%%MatrixMarket matrix array complex general\n%% mid: genforce,rfr=0,rfi=%.10g\n2 2\n",
                j, rfi);
    for (const auto& v : q) std::printf("%.17g %.17g\n", v.real(), v.imag());
    std::printf("}}\n");
  }
  return 0;
}
