#pragma once
// sa::cdr: IDL-driven CDR decoding without DDS (see README.md). Umbrella header.
#include "sa/cdr/decode.hpp"
#include "sa/cdr/format.hpp"
#include "sa/cdr/types.hpp"
#include "sa/cdr/value.hpp"
