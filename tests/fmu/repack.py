"""Copies a test FMU with one deliberate fault, for mannhil's message tests.

    repack.py IN.fmu OUT.fmu [--drop NAME] [--elf-machine N] [--nest DIR]

--drop leaves out the entry NAME; --elf-machine writes N as the ELF
e_machine of every binaries/*/*.so (as if built for another architecture);
--nest puts every entry under DIR/ (an archive of the folder, not its contents).
"""
import argparse
import struct
import zipfile

parser = argparse.ArgumentParser()
parser.add_argument("src")
parser.add_argument("dst")
parser.add_argument("--drop", action="append", default=[])
parser.add_argument("--elf-machine", type=int)
parser.add_argument("--nest")
args = parser.parse_args()

with zipfile.ZipFile(args.src) as src, zipfile.ZipFile(args.dst, "w") as dst:
    for entry in src.infolist():
        if entry.filename in args.drop:
            continue
        data = src.read(entry.filename)
        if args.elf_machine is not None and entry.filename.endswith(".so"):
            assert data[:4] == b"\x7fELF", entry.filename
            data = data[:18] + struct.pack("<H", args.elf_machine) + data[20:]
        name = f"{args.nest}/{entry.filename}" if args.nest else entry.filename
        dst.writestr(name, data)
