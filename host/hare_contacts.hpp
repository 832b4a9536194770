#pragma once
// The agitated bed's contact parameters as the user gives them (spec,
// section 3): data only, no engine code (the run file's readers include it);
// host/hare_materials.hpp turns them into the model's pair parameters.
#include <string>

#include "../kernels/hertz_slots.hpp"

namespace mixstress {

enum HareMaterial : int { kParticle = 0, kImpeller = 1, kVessel = 2 };

struct HareContacts {
  std::string model = "linear";         // or "hertz-mindlin" (scene key contact.model)
  std::string tangential = "history";   // or "slip": Coulomb slip without history (contact.tangential; linear only)
  double kn_pp = 1.2e5, kt_pp = 9.9e4;  // N/m
  double kn_pi = 8.5e5, kt_pi = 7.0e5;
  double kn_pv = 4.5e5, kt_pv = 3.7e5;
  double restitution = 0.42;
  double sliding_friction = 0.5;
  double rolling_friction = 0.1;
  double density_kg_m3 = 1300;
  // Hertz-Mindlin: the particle's modulus is a reduced one (about the
  // reference's particle-particle stiffness at an overlap of 1 % of the
  // radius), steel and glass their handbook values.
  ElasticMaterial particle{1.5e9, 0.3}, impeller{2.0e11, 0.3}, vessel{6.3e10, 0.22};
  double impact_velocity_m_s = 1;  // the Hertz contact-time estimate's impact speed (time step)
};

inline const char* const kHertzMindlinModel = "hertz-mindlin";
inline const char* const kSlipTangential = "slip";

}  // namespace mixstress
