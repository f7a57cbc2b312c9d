#pragma once
// A sparse LDLᵀ factorisation (SuiteSparse LDL) behind Ipopt 3.11's MA27 interface.
//
// Why: in Debian's Ipopt 3.11 the only linear solver is MUMPS 5.5, and every MUMPS call pays a
// fixed cost that dominates our small KKT systems (≈ 170 rows): most of an Ipopt iteration was
// spent there (callgrind). Ipopt 3.11 lets a program register its own MA27 routines
// (LSL_setMA27); these do a fixed-order, no-pivoting LDLᵀ whose pivot order keeps the KKT
// matrix's stage structure: primal variables in their natural (stage) order, each constraint
// multiplier right after the last primal variable it touches. Every multiplier is then
// eliminated after its primal neighbours, so its pivot is not the zero of the KKT's dual block,
// and the factor stays banded. Sylvester's law gives the inertia Ipopt needs from the signs
// of D; a pivot below the pivot tolerance reports "singular", and Ipopt regularises.
//
// The multiplier ordering needs to know which rows are primal, and the MA27 interface has no
// room for it: a solver names its count for the solves it runs on a thread with an LdlScope.

#include <IpoptConfig.h>
#include <IpTypes.hpp>

namespace ferro::mpc {

/// Registers the routines with Ipopt (idempotent); afterwards `linear_solver ma27` uses them.
void registerLdlAsMa27();

/// Makes `primal_count` the number of primal variables of the KKT systems the routines see on
/// this thread while the scope lives (Ipopt orders the augmented system primal variables first,
/// then the equality multipliers); the previous count is restored when it ends.
///
/// Why a thread-local count rather than state keyed on Ipopt's workspace arrays: Ipopt calls the
/// MA27 routines synchronously on the thread that runs the solve, so the solve's thread names
/// its solver exactly, and one solver solves on one thread at a time. Keying on the IKEEP/IW
/// arrays would need a locked registry of arrays that Ipopt may reallocate at any analysis,
/// and a fresh array does not say whose problem it is: the count would still have to come from
/// the solver.
class LdlScope {
 public:
  explicit LdlScope(int primal_count);
  ~LdlScope();
  LdlScope(const LdlScope&) = delete;
  LdlScope& operator=(const LdlScope&) = delete;

 private:
  int previous_;
};

}  // namespace ferro::mpc

// The MA27 routines themselves (Fortran-style arguments, 1-based indices), as Ipopt calls them;
// declared here so that tests can drive them directly.
extern "C" {
void ferro_ldl_ma27id(ipfint* icntl, double* cntl);
void ferro_ldl_ma27ad(ipfint* n, ipfint* nz, const ipfint* irn, const ipfint* icn, ipfint* iw, ipfint* liw,
                      ipfint* ikeep, ipfint* iw1, ipfint* nsteps, ipfint* iflag, ipfint* icntl, double* cntl,
                      ipfint* info, double* ops);
void ferro_ldl_ma27bd(ipfint* n, ipfint* nz, const ipfint* irn, const ipfint* icn, double* a, ipfint* la, ipfint* iw,
                      ipfint* liw, ipfint* ikeep, ipfint* nsteps, ipfint* maxfrt, ipfint* iw1, ipfint* icntl,
                      double* cntl, ipfint* info);
void ferro_ldl_ma27cd(ipfint* n, double* a, ipfint* la, ipfint* iw, ipfint* liw, double* w, ipfint* maxfrt, double* rhs,
                      ipfint* iw1, ipfint* nsteps, ipfint* icntl, double* cntl);
}
