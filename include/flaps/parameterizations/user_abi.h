/* The C interface between apex and a user-written subroutine (manual 6.4, appendix B).
 *
 * A user subroutine is compiled at run time into a shared object together with a small
 * support file that apex generates: the appendix-B routines (fetch, feterr, parval, getpar,
 * setpar, matvij, denom2-4) for Fortran, or the flaps/usersub.h interface for C++. Those
 * routines call back into apex through this table, which apex hands to the shared object
 * (flaps_usersub_bind) before each call. Only plain C types cross the boundary, so the
 * shared object and apex need not agree on the layout of any C++ class.
 *
 * Values are complex numbers stored as (re, im) pairs of doubles; a gradient is one such
 * pair per active parameter of the running analysis (nactive of them, in the table's
 * active order). Matrices are column-major.
 *
 * This header is read both by apex and, at run time, by the compiler building a user
 * subroutine; keep it C89 and free of other includes. */
#ifndef FLAPS_PARAMETERIZATIONS_USER_ABI_H
#define FLAPS_PARAMETERIZATIONS_USER_ABI_H

#define FLAPS_USERSUB_ABI 1

#ifdef __cplusplus
extern "C" {
#endif

typedef struct flaps_usersub_host {
  int abi;      /* FLAPS_USERSUB_ABI */
  void* call;   /* the evaluation in progress, passed back to every function */
  int nactive;  /* gradient length; 0 when the subroutine has no derivative arrays (Fortran) */

  /* Parameter `name` (len characters, trailing blanks ignored): internal units when
     external == 0, external units otherwise. value[2]; grad[2*nactive] (may be null).
     Returns 0, or non-zero after recording an error (then call fail). */
  int (*parval)(void* call, const char* name, long len, int external, double* value, double* grad);
  /* setpar (B.1.4): the value is in external units. */
  int (*setpar)(void* call, const char* name, long len, double external);
  /* A matrix of the database at the current parameters (B.1.1). On success *data points to
     nr*nc (re, im) pairs and *grad (when not null) to nactive such matrices, valid until the
     call ends; *isComplex tells the matrix's datatype. Returns 0, or non-zero with the reason
     kept for lastError (fetch does not fail the call: it reports through irr). */
  int (*fetch)(void* call, const char* name, long len, int* nr, int* nc, int* isComplex, const double** data,
               const double** grad);
  const char* (*lastError)(void* call);
  /* A denominator polynomial a[0] s^order + ... + a[order] evaluated by denom2-4 at s[2]:
     recorded for poles.esa and for the control-law singularity check. */
  void (*denom)(void* call, int order, const double* a, const double* s);
  /* Ends the call after a recorded error (does not return). */
  void (*fail)(void* call);
  /* Records an error raised inside the support code (STOP in Fortran ...); then call fail. */
  void (*error)(void* call, const char* message);
} flaps_usersub_host;

/* Exported by every user shared object. */
typedef void (*flaps_usersub_bind_fn)(const flaps_usersub_host* host);
/* The entry apex calls: a is nr*nc (re, im) pairs, followed for C++ subroutines by nactive
   matrices of derivative pairs; isComplex says how the result is read back. */
typedef void (*flaps_usersub_entry_fn)(int nr, int nc, double* a);

#ifdef __cplusplus
}
#endif

#endif
