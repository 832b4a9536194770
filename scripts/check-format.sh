#!/usr/bin/env bash
# Fails (and lists the places) when a tracked .hpp/.cpp differs from the
# style of .clang-format. clang-format-14 is Debian 12's (scripts/install-deps.sh);
# another version may format some constructs differently. MIXSTRESS_CLANG_FORMAT
# names another binary. To apply: git ls-files '*.hpp' '*.cpp' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
fmt=${MIXSTRESS_CLANG_FORMAT:-$(command -v clang-format-14 || command -v clang-format)}
git ls-files -z '*.hpp' '*.cpp' | xargs -0 "$fmt" --dry-run --Werror --style=file
