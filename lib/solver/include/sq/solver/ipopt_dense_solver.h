// A dense linear solver for Ipopt's small KKT systems, plugged in behind Ipopt's MA27 interface.
//
// Why: Debian's Ipopt 3.11 ships with MUMPS only, and MUMPS spends about 2-3 ms of fixed overhead
// on every factorisation (workspace set-up and structure bookkeeping), whatever the size; a grasp
// problem (6 variables, about 40 constraints) then costs ~100 ms where its linear algebra needs
// microseconds. Ipopt's linear-solver loader lets a program register MA27-compatible routines
// (LSL_setMA27, HSLLoader.h); these factorise densely with LAPACK Bunch-Kaufman LDL^T (dsytrf),
// whose block-diagonal D gives the inertia Ipopt asks for. Meant for systems up to a few
// hundred rows; bigger ones should keep MUMPS.
#pragma once

namespace sq {

// Registers the dense routines as Ipopt's "ma27" (idempotent, thread-safe). Afterwards an
// IpoptApplication with the option linear_solver = "ma27" uses them; other Ipopt users in the
// process that keep the default (mumps) are not affected. Returns false when this Ipopt build has
// no linear-solver loader.
bool RegisterIpoptDenseSolver();

}  // namespace sq
