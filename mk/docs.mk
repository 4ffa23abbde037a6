# Documentation written from the code: the table of fault kinds in docs/faults.md, from the
# registry in hil/sim/faults.py (tests/test_faults.py fails when it is stale).
.PHONY: faults-doc
faults-doc: $(STAMP)
	$(PY) -m ringclimb.hil.sim.faults docs/faults.md
