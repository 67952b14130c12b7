#include "elf_check.hpp"

#include <elf.h>

#include <cstdint>
#include <fstream>
#include <vector>

namespace mavplan::detail {

std::string elfProblem(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "cannot be read";
  in.seekg(0, std::ios::end);
  const std::uint64_t size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  Elf64_Ehdr eh{};
  if (size < sizeof eh || !in.read(reinterpret_cast<char*>(&eh), sizeof eh))
    return "is not an ELF shared library (too short)";
  if (eh.e_ident[EI_MAG0] != ELFMAG0 || eh.e_ident[EI_MAG1] != ELFMAG1 || eh.e_ident[EI_MAG2] != ELFMAG2 ||
      eh.e_ident[EI_MAG3] != ELFMAG3)
    return "is not an ELF shared library (no ELF magic)";
  if (eh.e_ident[EI_CLASS] != ELFCLASS64 || eh.e_type != ET_DYN) return "is not a 64-bit ELF shared library";
  if (eh.e_phentsize != sizeof(Elf64_Phdr) || eh.e_phnum == 0 || eh.e_phnum > 1000 ||
      eh.e_phoff + std::uint64_t(eh.e_phnum) * sizeof(Elf64_Phdr) > size)
    return "is damaged (its program headers lie outside the file)";
  std::vector<Elf64_Phdr> ph(eh.e_phnum);
  in.seekg(static_cast<std::streamoff>(eh.e_phoff));
  if (!in.read(reinterpret_cast<char*>(ph.data()),
               static_cast<std::streamsize>(ph.size() * sizeof(Elf64_Phdr))))
    return "is damaged (its program headers cannot be read)";
  for (const Elf64_Phdr& p : ph)
    if ((p.p_type == PT_LOAD || p.p_type == PT_DYNAMIC) && p.p_offset + p.p_filesz > size)
      return "is truncated (" + std::to_string(size) + " bytes; its segments need " +
             std::to_string(p.p_offset + p.p_filesz) + ")";
  if (eh.e_shoff != 0 && eh.e_shoff + std::uint64_t(eh.e_shnum) * eh.e_shentsize > size)
    return "is truncated (its section headers lie past the end of the file)";
  return "";
}

}  // namespace mavplan::detail
