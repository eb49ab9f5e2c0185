// param with code= (manual 6.4, 10.15.3 "User-Subroutine Parameterization Options"): a matrix
// made or modified by a user-written Fortran or C++ subroutine; see
// flaps/parameterizations/user_subroutine.h and docs/param.md.
#pragma once

#include "flaps/commands/command.h"

namespace flaps::commands {

// True when the param call names a subroutine (code=).
bool isUserSubroutineParam(const lang::CommandCall& call);
// Runs such a param command: one input or size=, extra=, datatype=, o=name{definitions},
// parameter definitions, code=, entry=, language=.
void runUserSubroutineParam(const lang::CommandCall& call, Context& ctx);

}  // namespace flaps::commands
