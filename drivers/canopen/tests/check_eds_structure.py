#!/usr/bin/python3
"""CiA 306 structure of the committed EDS files, read with Python's configparser (a parser that
owes nothing to handrig-eds).

    check_eds_structure.py DIR

Checks joint_controller.eds, force_torque_sensor.eds and tactile_array.eds in DIR: the required
sections ([FileInfo], [DeviceInfo], [DummyUsage], [MandatoryObjects], [OptionalObjects],
[ManufacturerObjects]); every object listed in exactly one object list, the list by its index
range (mandatory 0x1000, 0x1001, 0x1018; manufacturer 0x2000-0x5FFF; optional the rest), with
SupportedObjects equal to the entries listed; a section per listed object and no object section
unlisted; ObjectType 0x7 (with DataType, AccessType, DefaultValue, PDOMapping) or 0x8/0x9 with
SubNumber equal to the [XXXXsubN] sections present, sub-index 0 among them; DataType one of
CiA 301's static types, AccessType one of ro, wo, rw, rwr, rww, const; limits inside the type.
Exit status 0 when all hold, 1 otherwise (each failure printed).
"""
import configparser
import os
import re
import sys

FILES = ("joint_controller.eds", "force_torque_sensor.eds", "tactile_array.eds")
# CiA 301 static data types: index -> (min, max) for the integers, None for the others.
DATA_TYPES = {
    0x0001: (0, 1), 0x0002: (-2**7, 2**7 - 1), 0x0003: (-2**15, 2**15 - 1), 0x0004: (-2**31, 2**31 - 1),
    0x0005: (0, 2**8 - 1), 0x0006: (0, 2**16 - 1), 0x0007: (0, 2**32 - 1),
    0x0008: None, 0x0009: None, 0x000A: None, 0x000B: None, 0x000F: None,
}
ACCESS = {"ro", "wo", "rw", "rwr", "rww", "const"}
REQUIRED = ("FileInfo", "DeviceInfo", "DummyUsage", "MandatoryObjects", "OptionalObjects", "ManufacturerObjects")
OBJECT = re.compile(r"^[0-9A-Fa-f]{4}$")
SUB = re.compile(r"^([0-9A-Fa-f]{4})sub([0-9A-Fa-f]{1,2})$", re.IGNORECASE)

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message, flush=True)
    return condition


def number(text):
    """CiA 306: decimal, 0x hexadecimal, a leading 0 octal."""
    text = text.strip()
    if re.fullmatch(r"-?0[0-7]+", text):
        return int(text.replace("0", "0o", 1), 0)
    return int(text, 0)


def check_entry(name, section, eds):
    for key in ("ParameterName", "DataType", "AccessType", "PDOMapping"):
        check(key in section, f"{name}: [{section.name}] has no {key}")
    if "DataType" not in section:
        return
    data_type = number(section["DataType"])
    check(data_type in DATA_TYPES, f"{name}: [{section.name}] DataType 0x{data_type:04X} is no CiA 301 static type")
    check(section.get("AccessType", "") in ACCESS, f"{name}: [{section.name}] AccessType {section.get('AccessType')}")
    check(section.get("PDOMapping", "") in ("0", "1"), f"{name}: [{section.name}] PDOMapping {section.get('PDOMapping')}")
    check("DefaultValue" in section or section.get("AccessType") == "wo",
          f"{name}: [{section.name}] has no DefaultValue")
    limits = DATA_TYPES.get(data_type)
    if limits is None:
        return
    low, high = limits
    default = section.get("DefaultValue")
    if default is not None and default.upper().startswith("$NODEID"):
        default = default[len("$NODEID"):].lstrip("+")
        check(data_type == 0x0007, f"{name}: [{section.name}] $NODEID in a non-UNSIGNED32")
    for key in ("LowLimit", "HighLimit"):
        if key in section:
            limit = number(section[key])
            check(low <= limit <= high, f"{name}: [{section.name}] {key} {limit} outside the type")
    low = number(section["LowLimit"]) if "LowLimit" in section else low
    high = number(section["HighLimit"]) if "HighLimit" in section else high
    check(low <= high, f"{name}: [{section.name}] LowLimit above HighLimit")
    if default is not None and "$NODEID" not in section["DefaultValue"].upper():
        value = number(default)
        check(low <= value <= high, f"{name}: [{section.name}] DefaultValue {value} outside [{low}, {high}]")


def check_file(path):
    name = os.path.basename(path)
    eds = configparser.ConfigParser(interpolation=None, strict=True)
    eds.optionxform = str  # keys as written (CiA 306 spells them in mixed case)
    with open(path, encoding="ascii") as f:
        eds.read_file(f)  # strict: a duplicate section or key is an error
    for section in REQUIRED:
        check(eds.has_section(section), f"{name}: no [{section}]")
    check(eds.get("FileInfo", "FileName", fallback="") == name, f"{name}: FileInfo.FileName")
    check(eds.get("FileInfo", "EDSVersion", fallback="") == "4.0", f"{name}: FileInfo.EDSVersion")
    for key in ("VendorNumber", "ProductNumber", "RevisionNumber", "NrOfRXPDO", "NrOfTXPDO", "Granularity",
                "SimpleBootUpSlave", "BaudRate_1000", "LSS_Supported"):
        check(eds.has_option("DeviceInfo", key), f"{name}: DeviceInfo has no {key}")

    listed = {}
    for list_name in ("MandatoryObjects", "OptionalObjects", "ManufacturerObjects"):
        if not eds.has_section(list_name):
            continue
        section = eds[list_name]
        count = number(section.get("SupportedObjects", "-1"))
        keys = [k for k in section if k != "SupportedObjects"]
        check(sorted(keys, key=int) == [str(i) for i in range(1, count + 1)],
              f"{name}: [{list_name}] SupportedObjects={count} but entries {keys}")
        for k in keys:
            index = number(section[k])
            check(index not in listed, f"{name}: 0x{index:04X} in [{list_name}] and [{listed.get(index)}]")
            listed[index] = list_name
            if index in (0x1000, 0x1001, 0x1018):
                expected = "MandatoryObjects"
            elif 0x2000 <= index <= 0x5FFF:
                expected = "ManufacturerObjects"
            else:
                expected = "OptionalObjects"
            check(list_name == expected, f"{name}: 0x{index:04X} in [{list_name}], belongs in [{expected}]")
    for index in (0x1000, 0x1001, 0x1018):
        check(listed.get(index) == "MandatoryObjects", f"{name}: mandatory object 0x{index:04X} not listed")

    objects = {int(s, 16) for s in eds.sections() if OBJECT.match(s)}
    check(objects == set(listed), f"{name}: object sections {sorted(objects ^ set(listed))} listed/present mismatch")
    subs = {}
    for s in eds.sections():
        m = SUB.match(s)
        if m:
            subs.setdefault(int(m.group(1), 16), set()).add(int(m.group(2), 16))
    for index in sorted(objects):
        section = eds[f"{index:04X}"]
        object_type = number(section.get("ObjectType", "0x7"))
        check(object_type in (0x7, 0x8, 0x9), f"{name}: [{index:04X}] ObjectType 0x{object_type:X}")
        check("ParameterName" in section, f"{name}: [{index:04X}] has no ParameterName")
        if object_type == 0x7:
            check(index not in subs, f"{name}: variable 0x{index:04X} has sub sections")
            check_entry(name, section, eds)
            continue
        present = subs.get(index, set())
        check(number(section.get("SubNumber", "-1")) == len(present),
              f"{name}: [{index:04X}] SubNumber={section.get('SubNumber')} but {len(present)} sub sections")
        check(0 in present, f"{name}: [{index:04X}] has no sub-index 0")
        if 0 in present:
            highest = number(eds[f"{index:04X}sub0"].get("DefaultValue", "-1"))
            check(highest == max(present) or index == 0x1003,
                  f"{name}: [{index:04X}sub0] DefaultValue {highest}, highest sub-index present {max(present)}")
        for sub in sorted(present):
            sub_section = eds[f"{index:04X}sub{sub:X}"]
            check(number(sub_section.get("ObjectType", "0x7")) == 0x7, f"{name}: [{sub_section.name}] ObjectType")
            check_entry(name, sub_section, eds)
    for index in subs:
        check(index in objects, f"{name}: sub sections of 0x{index:04X} without its object section")
    dummy = eds["DummyUsage"] if eds.has_section("DummyUsage") else {}
    for d in ("Dummy0005", "Dummy0007"):
        check(dummy.get(d) == "1", f"{name}: DummyUsage {d} != 1")
    print(f"{name}: {len(objects)} objects, {sum(len(s) for s in subs.values())} sub-entries", flush=True)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    for f in FILES:
        path = os.path.join(sys.argv[1], f)
        if check(os.path.isfile(path), f"{path} missing"):
            try:
                check_file(path)
            except (configparser.Error, ValueError, KeyError) as error:
                check(False, f"{f}: {type(error).__name__}: {error}")
    print("FAILED" if failures else "OK", f"({len(failures)} failures)", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
