"""Other planning languages, read into midca: HDDL (IPC 2020's HTN track) and PDDL.

`read_domain` and `read_problem` parse a file into dataclasses (`midca.lang.hddl`);
`translate` writes a midca domain folder from them (`midca.lang.to_midca`, whose
docstring gives the rules of the mapping); `load` translates into a temporary folder and
loads the result, so that midca can plan for HDDL and PDDL problems directly; plans
themselves are written and read in IPC 2020's format, and the others people use, by
`midca.lang.ipc`:

```python
from midca import lang
domain, problem, names = lang.load("Transport/domain.hddl", "Transport/pfile01.hddl")
names.to_source("pick_up")     # 'pick_up'
```
"""
from midca.lang.hddl import read_domain, read_problem
from midca.lang.to_midca import Names, is_source, load, translate, translation

__all__ = ["Names", "is_source", "load", "read_domain", "read_problem", "translate", "translation"]
