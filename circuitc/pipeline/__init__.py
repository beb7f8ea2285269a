"""`circuitc run`: the stages from evolution to the report, resumable stage by stage."""
