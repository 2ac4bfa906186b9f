"""The functions a shared library exports, read from the file itself (ELF,
PE/COFF, Mach-O 64; no tool of the target's needed), so that a native FMU
built for a platform this machine cannot run is still checked: its table
must list every function of the FMI version's API (`missing`)."""

import re
import struct
from pathlib import Path


def _elf(data: bytes) -> set:
    """Defined global symbols of .dynsym (64-bit little-endian ELF)."""
    shoff, = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum = struct.unpack_from("<HH", data, 0x3A)
    sections = [struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * shentsize) for i in range(shnum)]
    out = set()
    for name, kind, _, _, offset, size, link, _, _, entsize in sections:
        if kind != 11:  # SHT_DYNSYM
            continue
        strings = sections[link]
        for k in range(size // entsize):
            st_name, st_info, _, st_shndx = struct.unpack_from("<IBBH", data, offset + k * entsize)
            if st_shndx != 0 and st_info >> 4 in (1, 2):  # defined, GLOBAL or WEAK
                start = strings[4] + st_name
                out.add(data[start:data.index(b"\0", start)].decode())
    return out


def _pe(data: bytes) -> set:
    """Names of the export directory (PE32+)."""
    pe, = struct.unpack_from("<I", data, 0x3C)
    nsections, = struct.unpack_from("<H", data, pe + 6)
    opt_size, = struct.unpack_from("<H", data, pe + 20)
    opt = pe + 24
    export_rva, = struct.unpack_from("<I", data, opt + 112)  # data directory 0 of PE32+
    table = opt + opt_size
    sections = [struct.unpack_from("<8sIIII", data, table + 40 * i) for i in range(nsections)]

    def at(rva):
        for _, vsize, vaddr, rawsize, rawptr in sections:
            if vaddr <= rva < vaddr + max(vsize, rawsize):
                return rva - vaddr + rawptr
        raise ValueError(f"RVA {rva:#x} outside the sections")

    d = at(export_rva)
    n_names, = struct.unpack_from("<I", data, d + 24)
    names_rva, = struct.unpack_from("<I", data, d + 32)
    out = set()
    for k in range(n_names):
        rva, = struct.unpack_from("<I", data, at(names_rva) + 4 * k)
        start = at(rva)
        out.add(data[start:data.index(b"\0", start)].decode())
    return out


def _macho(data: bytes) -> set:
    """External defined symbols of LC_SYMTAB (Mach-O 64), without the leading underscore."""
    ncmds, = struct.unpack_from("<I", data, 16)
    at, out = 32, set()
    for _ in range(ncmds):
        cmd, size = struct.unpack_from("<II", data, at)
        if cmd == 0x2:  # LC_SYMTAB
            symoff, nsyms, stroff, _ = struct.unpack_from("<IIII", data, at + 8)
            for k in range(nsyms):
                strx, kind, _, _, _ = struct.unpack_from("<IBBHQ", data, symoff + 16 * k)
                if kind & 0x01 and kind & 0x0E == 0x0E:  # N_EXT, N_SECT
                    start = stroff + strx
                    out.add(data[start:data.index(b"\0", start)].decode().removeprefix("_"))
        at += size
    return out


def exported(path) -> set:
    """The exported function names of a shared library (.so, .dll or .dylib)."""
    data = Path(path).read_bytes()
    if data[:4] == b"\x7fELF":
        return _elf(data)
    if data[:2] == b"MZ":
        return _pe(data)
    if data[:4] == b"\xcf\xfa\xed\xfe":
        return _macho(data)
    raise ValueError(f"{path}: not an ELF, PE or Mach-O 64 library")


# FMI 2.0's functions for model exchange only (2.0.4 section 3.2.1), which a co-simulation FMU need not export;
# FMI 3.0 asks every function of every interface type of every FMU (3.0 section 2.2.1).
MODEL_EXCHANGE_2 = ("fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
                    "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives",
                    "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates")


def api_functions(fmi: int) -> list:
    """The functions a co-simulation FMU of FMI `fmi` exports: the typedefs of fmpy's fmi2FunctionTypes.h
    (fmi3FunctionTypes.h), less those of model exchange in FMI 2.0."""
    import fmpy

    header = (Path(fmpy.__file__).parent / "c-code" / f"fmi{fmi}FunctionTypes.h").read_text()
    text = re.sub(r"/\*.*?\*/", "", header, flags=re.S)
    return sorted(set(re.findall(r"\b(fmi[23]\w+)TYPE\s*\(", text)) - set(MODEL_EXCHANGE_2))


def missing(path, fmi: int) -> list:
    """The functions of api_functions(fmi) that the library at path does not export."""
    have = exported(path)
    return [f for f in api_functions(fmi) if f not in have]
