"""Edges of the system that touch sockets and files: SSL log files, UDP receivers/senders.

Import from the submodules (`smallsize.io.logfile`, `smallsize.io.udp`, `smallsize.io.ports`);
nothing here is imported eagerly, so `import smallsize.io` stays cheap.
"""
