"""Robots that leave circuitc's simulator: the compiled circuit run in another simulator.

:mod:`circuitc.transfer.enki` builds and runs the Enki program (the robot's ``circuit.c`` in
Enki, readings converted as the Khepera firmware converts them), :mod:`circuitc.transfer.scenario`
writes the worlds, bodies and starts it reads, and :mod:`circuitc.transfer.compare` runs a robot
in both simulators on the same starts and reports the task's figures side by side.
"""
