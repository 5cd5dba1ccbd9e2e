#include "experiments/code_version.h"

#include <elf.h>
#include <link.h>

#include <cstring>

#include "absl/strings/escaping.h"

namespace orpose {
namespace {

// dl_iterate_phdr visits the executable first; reads its NT_GNU_BUILD_ID note.
int FindBuildId(dl_phdr_info* info, size_t, void* data) {
  std::string* id = static_cast<std::string*>(data);
  for (int p = 0; p < info->dlpi_phnum; ++p) {
    const ElfW(Phdr)& header = info->dlpi_phdr[p];
    if (header.p_type != PT_NOTE) continue;
    const char* note = reinterpret_cast<const char*>(info->dlpi_addr + header.p_vaddr);
    const char* end = note + header.p_memsz;
    while (note + sizeof(ElfW(Nhdr)) <= end) {
      const auto* nhdr = reinterpret_cast<const ElfW(Nhdr)*>(note);
      const char* name = note + sizeof(ElfW(Nhdr));
      const char* desc = name + ((nhdr->n_namesz + 3) & ~3u);
      if (nhdr->n_type == NT_GNU_BUILD_ID && nhdr->n_namesz == 4 &&
          std::memcmp(name, "GNU", 4) == 0) {
        *id = absl::BytesToHexString(absl::string_view(desc, nhdr->n_descsz));
        return 1;
      }
      note = desc + ((nhdr->n_descsz + 3) & ~3u);
    }
  }
  return 1;  // only the executable
}

}  // namespace

std::string CodeVersion() {
  static const std::string* const kVersion = [] {
    auto* id = new std::string("unknown");
    dl_iterate_phdr(&FindBuildId, id);
    return id;
  }();
  return *kVersion;
}

}  // namespace orpose
