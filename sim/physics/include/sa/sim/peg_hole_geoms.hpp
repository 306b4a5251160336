#pragma once
// The peg and the hole fixture as ODE user geometry classes (dCreateGeomClass; 2 of ODE's 4
// user class slots). Their collider runs PegHoleCollider in the hole frame and reports
// ODE contacts in the world frame with ODE's convention (normal points into o1, moving o1
// along it by depth separates). The hole geom is static (no body); the peg geom's own frame
// is the peg frame P (tip centre, z out of the tip), attach it to a body with an offset.
//
// Both geoms reference one PegHoleCollider that the owner keeps alive longer than them.
// The collider is noexcept: nothing propagates into ODE's C call stack.
#include "sa/sim/ode.hpp"
#include "sa/sim/peg_hole_contact.hpp"

namespace sa::sim {

GeomHandle create_hole_geom(PegHoleCollider& collider, const Eigen::Isometry3d& O_T_H);
GeomHandle create_peg_geom(PegHoleCollider& collider);

int hole_geom_class();
int peg_geom_class();

}  // namespace sa::sim
