# Protocol: regenerate the firmware's C pack/unpack from protocol/ringclimb.dbc (commit the result).
.PHONY: protocol protocol-check

protocol: $(STAMP)
	$(PY) -m ringclimb.protocol.generate

protocol-check: $(STAMP)
	$(PY) -m ringclimb.protocol.generate --check
