#pragma once
// What every reader of a user's file checks first, and text a user's bytes may hold, made safe
// to write as JSON.

#include <string>

#include "velopose/io/errors.h"

namespace velopose::io {

// Throws InputError naming `path` when it is a folder (or another thing that is not a file):
// "PATH: is a folder, expected a file". A path that is not there passes: the reader's own
// message says so. `what` names the file's role in the message
// when not empty ("PATH: is a folder, expected the baseline summary.json").
void RequireFile(const std::string& path, const std::string& what = "");

// `text` as valid UTF-8: every byte that is not part of a valid UTF-8 sequence is written as
// the four characters \xNN (its hex value), so a file name or a message quoting a file's bytes
// can go into JSON whatever those bytes are, and still says which bytes they were.
std::string ValidUtf8(const std::string& text);

}  // namespace velopose::io
