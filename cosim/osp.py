"""OSP system structure (OspSystemStructure.xml, Open Simulation Platform) of a
scene: the FMUs it needs, their parameters as initial values and the nine
kinematics connected from TankMotion (and ShipRoll) to each solver and the
solver's moment back to ShipRoll (cosim.master.connections), so that libcosim (or any
OSP host) runs the same co-simulation as `slosh run --coupling jacobi`."""

from xml.dom import minidom
from xml.etree import ElementTree as ET

from cosim.master import connections, instances, jacobi
from fmus.parameters import fmi_type

NAMESPACE = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"


def _initial_values(parent, values: dict) -> None:
    iv = ET.SubElement(parent, "InitialValues")
    for name, value in values.items():
        ET.SubElement(ET.SubElement(iv, "InitialValue", variable=name), fmi_type(value),
                      value=value if isinstance(value, str) else repr(value))


def system_structure(scene, fmu_dir: str = "fmus") -> str:
    """The OspSystemStructure.xml text of the scene; FMU sources are
    fmu_dir/<Name>.fmu, relative to the XML file."""
    step = repr(scene.run.comm_step)
    root = ET.Element("OspSystemStructure", xmlns=NAMESPACE, version="0.1")
    ET.SubElement(root, "StartTime").text = "0.0"
    ET.SubElement(root, "BaseStepSize").text = step
    ET.SubElement(root, "Algorithm").text = "fixedStep"
    sims = ET.SubElement(root, "Simulators")
    units = instances(jacobi(scene))
    for name, fmu, values in units:
        sim = ET.SubElement(sims, "Simulator", name=name, source=f"{fmu_dir}/{fmu}.fmu", stepSize=step)
        _initial_values(sim, values)
    conns = ET.SubElement(root, "Connections")
    for src, var, dst, inp in connections(scene):
        c = ET.SubElement(conns, "VariableConnection")
        ET.SubElement(c, "Variable", simulator=src, name=var)
        ET.SubElement(c, "Variable", simulator=dst, name=inp)
    text = minidom.parseString(ET.tostring(root, encoding="unicode")).toprettyxml(indent="  ")
    header = (f"<!-- scene {scene.name}, solvers {', '.join(scene.run.solvers) or 'none'}: written by `slosh osp`;"
              " regenerate rather than edit -->")
    declaration, body = text.split("\n", 1)
    return f"{declaration}\n{header}\n{body}"
