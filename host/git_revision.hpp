#pragma once
// The git revision of the checkout the binary was built from ("abc1234",
// "abc1234-dirty" with uncommitted changes, "unknown" outside a checkout).

namespace mixstress {
const char* git_revision();
}  // namespace mixstress
