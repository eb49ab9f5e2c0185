// NASTRAN OUTPUT4 matrix files (manual 1.1.1 and 10.12 "output4"; algorithms.md "NASTRAN OUTPUT4").
//
// A file holds any number of matrices, each a header (NCOL, NROW, NFORM, NTYPE, NAME) followed
// by one record per stored column and an end record with ICOL = NCOL + 1. Columns are stored
// either dense (IROW = first stored row, then consecutive values) or sparse (IROW = 0, then
// "strings" of consecutive rows, each introduced by a string header: one word
// IS = IROW + 65536 (L + 1) for ordinary matrices, two words (L + 1, IROW) for BIGMAT, where L
// is the number of data words in the string). NROW < 0 in the header marks BIGMAT. Complex
// values are (re, im) pairs. Forms: 1 square, 2 rectangular, 3 diagonal, 4 lower, 5 upper,
// 6 symmetric, 8 identity, 9 pseudo-identity; types: 1 real single, 2 real double, 3 complex
// single, 4 complex double.
//
// Text files: the header line is `4I8,A8` then the Fortran format of the values (`1P,5E16.9`,
// `1P,3E23.16` ...), which gives the field width used to split values that touch; column headers
// are `3I8`; NW counts the numbers printed. Binary files are Fortran unformatted sequential
// records (a length word before and after each record) in either byte order, with 4-byte
// (32-bit) or 8-byte (64-bit, "i8") integers and record markers; all are detected from the
// first record. In binary files NW counts machine words, so a double takes two 4-byte words.
//
// Reading a form: identity and pseudo-identity forms with no stored columns become the unit
// matrix; a diagonal form stored as one column becomes the square diagonal matrix; a symmetric
// form stored as one triangle is mirrored. Everything else is taken exactly as stored.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "flaps/formats/matrix.h"

namespace flaps::formats {

std::vector<NamedMatrix> readOp4(const std::string& path, const ReadLimits& limits = {});
// `fileName` is used in error messages only.
std::vector<NamedMatrix> readOp4Bytes(std::string_view bytes, const std::string& fileName,
                                      const ReadLimits& limits = {});

bool looksLikeBinaryOp4(std::string_view bytes);
bool looksLikeTextOp4(std::string_view bytes);

struct Op4WriteOptions {
  enum class Storage { Auto, Dense, Sparse };  // Auto: sparse for sparse matrices
  bool binary = false;
  bool bigEndian = false;    // binary only
  int intBytes = 4;          // binary only: 4 (32-bit) or 8 (64-bit integers and markers)
  Storage storage = Storage::Auto;
  bool bigmat = false;       // BIGMAT headers and strings (forced when rows >= 65536)
};

// Names longer than 8 characters are an error (the header field holds 8). A matrix's `form`
// is written as given (0 becomes 1 or 2 by shape); its precision chooses single or double
// type. Text files use 1P,3E23.16 for double and 1P,5E16.9 for single precision, so values
// read back bit-exactly.
std::string writeOp4Bytes(const std::vector<NamedMatrix>& matrices, const Op4WriteOptions& opt = {});
void writeOp4(const std::string& path, const std::vector<NamedMatrix>& matrices,
              const Op4WriteOptions& opt = {});

}  // namespace flaps::formats
