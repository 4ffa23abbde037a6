"""The virtual CAN bus, for machines whose kernel has no SocketCAN: the socketcand rawmode codec
(:mod:`hil.bus.socketcand`: handshake, send and frame elements, the stream scan) and the hub
that relays frames between its clients on 127.0.0.1 (:mod:`hil.bus.hub`, ``ringclimb hub``), so
that the firmware nodes, the host library and python-can's stock tools share one bus."""
