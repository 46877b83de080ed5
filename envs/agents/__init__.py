"""Real agents: clients that play a robot on an external simulation server."""
