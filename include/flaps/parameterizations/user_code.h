// Run-time compilation and loading of user-written subroutines (manual 6.4, appendix B).
//
// The source of a subroutine (a data block of the deck or a file) is compiled in the job's
// private directory ($axtmp, decisions.md) into a shared object and loaded with dlopen:
//
//   Fortran 77 (fixed or free form): gfortran with REAL and COMPLEX promoted to double
//     precision (-fdefault-real-8), so parval, the matrix and every constant carry 16
//     digits; -fno-automatic gives F77's static locals. The subroutine is
//     `subroutine name(nr, a)` or `subroutine name(nr, nc, a)`, the matrix declared real or
//     complex (which sets the output datatype, 10.15.3). A support file generated here
//     supplies fetch, feterr, parval, getpar, setpar, matvij and denom2-4 (appendix B), and
//     turns STOP and run-time errors into errors of the job.
//   C++ (on the project's AD type, appendix K): `void name(int nr, int nc, Ad* a)` with
//     flaps/usersub.h; compiled with g++ against include/ and src/parameters/ad.cpp of the
//     installation ($AXROOT), so derivatives with respect to the actives are exact.
//
// Errors are located in the deck: a compile error shows the compiler's messages with the
// file positions mapped to the deck lines of the data block; a missing subroutine or a
// wrong signature is reported at the subroutine's line (or the code= option). Compiled
// objects are cached per process by the hash of language, entry and text.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "flaps/core/error.h"
#include "flaps/parameterizations/user_abi.h"

namespace flaps::parameterizations {

enum class UserLanguage { Fortran = 0, Cpp = 1 };
const char* languageName(UserLanguage l);

// Where the source came from, to map compiler positions back to the user's text.
struct UserSourceOrigin {
  std::string name;      // the code= value: data-block or file name
  std::string file;      // the deck (for a data block) or the file, as messages name it
  int firstLine = 1;     // line in `file` of the source's first line
  bool dataBlock = false;
};

struct UserSource {
  UserLanguage language = UserLanguage::Fortran;
  std::string text;
  std::string entry;  // the subroutine's name; empty: chosen by analyze()
  UserSourceOrigin origin;
};

// What the source declares, found before compiling (Fortran) so that mistakes are reported
// in the user's terms.
struct UserSignature {
  std::string entry;        // subroutine name as written
  int arguments = 3;        // 2: (nr, a); 3: (nr, nc, a)
  bool isComplex = true;    // the matrix argument's declaration (Fortran); C++: by datatype=
  int line = 0;             // line of the subroutine statement in the source (1-based)
};

// Guesses the language of a data block without an extension: Fortran when a `subroutine`
// statement starts a line, C++ otherwise. A file's extension decides first (.f .for .f77
// .f90: Fortran; .cc .cpp .cxx .C: C++).
UserLanguage detectLanguage(const std::string& name, const std::string& text);

// Checks the source and finds its entry (throws a located flaps::Error).
UserSignature analyze(const UserSource& src);

// A loaded shared object. Calls must hold `lock` (user code need not be reentrant).
class LoadedCode {
 public:
  ~LoadedCode();
  LoadedCode(const LoadedCode&) = delete;
  LoadedCode& operator=(const LoadedCode&) = delete;
  flaps_usersub_bind_fn bind = nullptr;
  flaps_usersub_entry_fn entry = nullptr;
  UserSignature signature;
  std::string library;  // path of the shared object
  std::mutex lock;

 private:
  friend std::shared_ptr<LoadedCode> loadUserCode(const UserSource& src);
  LoadedCode() = default;
  void* handle_ = nullptr;
};

// Compiles (once per process per source) and loads. Throws a located flaps::Error.
std::shared_ptr<LoadedCode> loadUserCode(const UserSource& src);

// The directory compiled objects go to: $axtmp when the job set it, otherwise a private
// directory made for the process (removed at exit).
std::string userCodeDirectory();

// Maps "path:L:C:" positions (and gfortran's "  L |" source gutters) in compiler output from
// the compiled file to the user's file and lines; exposed for tests.
std::string mapCompilerOutput(const std::string& output, const std::string& compiledPath,
                              const UserSourceOrigin& origin, int lineShift);

}  // namespace flaps::parameterizations
