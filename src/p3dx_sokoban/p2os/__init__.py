"""The P2OS/ARCOS robot protocol: codec (pure), robot parameters, driver logic, link."""
