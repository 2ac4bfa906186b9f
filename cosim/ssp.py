"""SSP 1.0 archive (System Structure and Parameterization, Modelica
Association, 2019) of a scene, for C++ hosts such as the ecos command line:
SystemStructure.ssd with one component per FMU (resources/<Name>.fmu), the
nine kinematics connected from TankMotion (and ShipRoll) to each solver and
the solver's moment back to ShipRoll (cosim.master.connections), the solvers'
outputs as connectors, and each component's parameters as one inline
parameter set named after the scene (ssd:ParameterBindings/ssd:ParameterValues);
the default experiment runs 0 to run.t_end. The host runs the same
co-simulation as `slosh run --coupling jacobi` when it steps every FMU from
the outputs of the step before (ecos's fixed-step algorithm, libcosim's)."""

import zipfile
from pathlib import Path
from xml.dom import minidom
from xml.etree import ElementTree as ET

from cosim.master import connections, instances, jacobi
from fmus.parameters import KINEMATICS, LOAD_OUTPUTS, PROBE_OUTPUTS, fmi_type

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)


def _q(tag: str) -> str:
    prefix, name = tag.split(":")
    return f"{{{NS[prefix]}}}{name}"


def _connectors(parent, names, kind) -> None:
    for name in names:
        ET.SubElement(ET.SubElement(parent, _q("ssd:Connector"), name=name, kind=kind), _q("ssc:Real"))


def _parameter_set(component, name: str, values: dict) -> None:
    bindings = ET.SubElement(component, _q("ssd:ParameterBindings"))
    pvalues = ET.SubElement(ET.SubElement(bindings, _q("ssd:ParameterBinding")), _q("ssd:ParameterValues"))
    pset = ET.SubElement(pvalues, _q("ssv:ParameterSet"), version="1.0", name=name)
    params = ET.SubElement(pset, _q("ssv:Parameters"))
    for var, value in values.items():
        ET.SubElement(ET.SubElement(params, _q("ssv:Parameter"), name=var), _q(f"ssv:{fmi_type(value)}"),
                      value=value if isinstance(value, str) else repr(value))


def system_structure(scene, parameter_set: str = "") -> str:
    """The SystemStructure.ssd text of the scene; parameter_set names the
    parameter set (default: the scene's name)."""
    units = instances(jacobi(scene))
    root = ET.Element(_q("ssd:SystemStructureDescription"), version="1.0", name=scene.name)
    system = ET.SubElement(root, _q("ssd:System"), name=scene.name,
                           description=f"scene {scene.name}, solvers {', '.join(scene.run.solvers) or 'none'}: "
                                       f"written by `slosh ssp`; regenerate rather than edit")
    elements = ET.SubElement(system, _q("ssd:Elements"))
    for name, fmu, values in units:
        comp = ET.SubElement(elements, _q("ssd:Component"), name=name, type="application/x-fmu-sharedlibrary",
                             source=f"resources/{fmu}.fmu")
        conns = ET.SubElement(comp, _q("ssd:Connectors"))
        if name == "motion":
            _connectors(conns, KINEMATICS, "output")
        elif name == "ship":
            _connectors(conns, ("tank_moment",), "input")
            _connectors(conns, KINEMATICS, "output")
        else:
            _connectors(conns, KINEMATICS, "input")
            _connectors(conns, tuple(PROBE_OUTPUTS) + LOAD_OUTPUTS, "output")
        _parameter_set(comp, parameter_set or scene.name, values)
    links = ET.SubElement(system, _q("ssd:Connections"))
    for src, var, dst, inp in connections(scene):
        ET.SubElement(links, _q("ssd:Connection"), startElement=src, startConnector=var,
                      endElement=dst, endConnector=inp)
    ET.SubElement(root, _q("ssd:DefaultExperiment"), startTime="0.0", stopTime=repr(scene.run.t_end))
    return minidom.parseString(ET.tostring(root, encoding="unicode")).toprettyxml(indent="  ")


def write_ssp(scene, path, fmu_paths: dict) -> Path:
    """Write the .ssp archive (a zip): SystemStructure.ssd and the scene's FMUs
    under resources/ (fmu_paths: FMU name -> built file)."""
    path = Path(path)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", system_structure(scene))
        for _, fmu, _ in instances(scene):
            z.write(fmu_paths[fmu], f"resources/{fmu}.fmu")
    return path
