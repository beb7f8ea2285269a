"""Circuit trees: the AST, the parser and printer of the paper's notation, validation and the
reference interpreter."""

from circuitc.tree.ast import (
    Compare,
    Const,
    Gate,
    Node,
    Op,
    Pos,
    Prog,
    Sensor,
    SensorKind,
    children_of,
    is_boolean,
    is_operand,
    postorder,
    walk,
)
from circuitc.tree.interpret import (
    BatchInterpreter,
    SensorLayout,
    delay_count,
    evaluate,
    evaluate_sequence,
    sensor_layout,
)
from circuitc.tree.parser import MAX_NESTING, parse, parse_file, parse_node
from circuitc.tree.printer import to_json, to_pretty, to_text
from circuitc.tree.validate import (
    EVOLVED_BODY_RULES,
    KHEPERA_RULES,
    SensorRules,
    TreeSummary,
    depth,
    distinct_sensors,
    size,
    summarize,
    validate,
)

#: the brain evolved together with its body in the paper (Lee 2000, section 5.1)
PAPER_BRAIN = (
    "(PROG (> IR 0.97 IR 0.52) (OR (OR (AND (> IR 0.97 IR 0.19) (> IR 0.97 IR 0.21)) "
    "(> IR 0.97 IR 0.60)) (> IR 0.21 IR 0.23)) (> IR 0.83 IR 0.71))"
)

__all__ = [
    "Compare",
    "Const",
    "Gate",
    "Node",
    "Op",
    "Pos",
    "Prog",
    "Sensor",
    "SensorKind",
    "children_of",
    "is_boolean",
    "is_operand",
    "postorder",
    "walk",
    "BatchInterpreter",
    "SensorLayout",
    "delay_count",
    "evaluate",
    "evaluate_sequence",
    "sensor_layout",
    "MAX_NESTING",
    "parse",
    "parse_file",
    "parse_node",
    "to_json",
    "to_pretty",
    "to_text",
    "EVOLVED_BODY_RULES",
    "KHEPERA_RULES",
    "SensorRules",
    "TreeSummary",
    "depth",
    "distinct_sensors",
    "size",
    "summarize",
    "validate",
    "PAPER_BRAIN",
]
