#pragma once
// WVS_SOURCE_DIR, the checkout a program was built from, for the targets that link wvs_source_dir
// (the top-level CMakeLists.txt): a function defined in one generated source rather than the path
// as a string literal on every command line, so that the objects that read it do not depend on
// where the checkout is and ccache shares them between clones.
const char* wvs_source_dir() noexcept;
#define WVS_SOURCE_DIR (::wvs_source_dir())
