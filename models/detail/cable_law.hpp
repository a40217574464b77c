#pragma once
/// The cable tension laws, shared by the static sag solvers (models/sag_paper.cpp,
/// models/sag_elastic.cpp) and the dynamics (models/detail/dynamics_forces.cpp). Not a
/// public API. Every function works on one segment; tensions, stiffnesses and energies
/// are in whatever total the caller passes (one cable or the whole bundle).
///
/// - paper (Cheng & Hughes, "Dynamic System Model"): T = T_pre + k·max(0, L − L′), with
///   L the stretched length and L′ the chord (straight length) of the segment.
/// - elastic: tension-only EA/L₀ with the rest length L₀ = L′/(1 + T_pre/EA) that gives
///   the pretension when straight: T = EA·max(0, L − L₀)/L₀.
#include <algorithm>

namespace cafes::cable_law {

/// T and ∂T/∂L of a segment, N and N/m.
struct Tension {
  double T_N = 0;
  double dT_dL_N_per_m = 0;
};

/// L − L′ without cancellation for a segment with chord D >= 0 and rise dz, L = √(D² + dz²).
inline double elongation(double chord_m, double rise_m, double length_m) {
  return rise_m * rise_m / (length_m + chord_m);
}

/// Paper law from the elongation L − L′ (m), stiffness k (N/m) and pretension (N).
inline Tension paper(double k_N_per_m, double pretension_N, double elongation_m) {
  return elongation_m > 0 ? Tension{pretension_N + k_N_per_m * elongation_m, k_N_per_m} : Tension{pretension_N, 0.0};
}

/// Potential of the paper law relative to the straight segment, J: T_pre·e + ½k·max(0, e)².
inline double paper_energy_J(double k_N_per_m, double pretension_N, double elongation_m) {
  const double s = std::max(0.0, elongation_m);
  return pretension_N * elongation_m + 0.5 * k_N_per_m * s * s;
}

/// Rest length of an elastic segment whose straight chord carries the pretension, m.
inline double rest_length_m(double chord_m, double pretension_N, double EA_N) {
  return chord_m / (1.0 + pretension_N / EA_N);
}

/// Elastic law for a segment of rest length L₀ stretched to L (m), axial stiffness EA (N).
inline Tension elastic(double EA_N, double rest_length_m, double length_m) {
  const double ext = length_m - rest_length_m;
  return ext > 0 ? Tension{EA_N * ext / rest_length_m, EA_N / rest_length_m} : Tension{0.0, 0.0};
}

/// Strain energy of the elastic law, J: ½·EA/L₀·max(0, L − L₀)².
inline double elastic_energy_J(double EA_N, double rest_length_m, double length_m) {
  const double ext = std::max(0.0, length_m - rest_length_m);
  return 0.5 * EA_N / rest_length_m * ext * ext;
}

}  // namespace cafes::cable_law
