"""What every PELEA client node does: register with Monitoring, wait for START, answer
requests until STOP (pelea.md 8.2); and the world a configuration names."""
from .. import xpddl
from ..core import Msg
from ..pddl.reader import load_problem_and_domain
from ..transport import Client


def log(name, text):
    print("[%s] %s" % (name, text), flush=True)


def load_world(config):
    """(domain file, domain, problem) named by GENERAL.DOMAIN / GENERAL.PROBLEM."""
    domain_file = config.path_value("GENERAL", "DOMAIN")
    problem_file = config.path_value("GENERAL", "PROBLEM")
    return load_problem_and_domain(problem_file, domain_file)


class ClientNode:
    """Register, wait for START, serve until STOP."""
    node_type = None

    def __init__(self, config, name):
        self.config = config
        self.name = name
        self.key = config.mission_key()
        self.client = Client(config.get("GENERAL", "IP"), config.integer("GENERAL", "PORT"),
                             name, self.node_type, key=self.key, on_link=self.on_link,
                             on_halt=self.on_halt)

    def log(self, text):
        log(self.name, text)

    def run(self):
        self.client.register()
        self.log("registered with Monitoring at %s, waiting for START" % self.client.address)
        try:
            while True:
                message = self.client.receive(1.0)
                if message is None:
                    continue
                if message.type == Msg.STOP:
                    self.log("STOP")
                    return 0
                if message.type == Msg.START:
                    self.log("START")
                    continue
                try:
                    reply_type, content = self.handle(message)
                except Exception as e:            # reported, never swallowed
                    self.log("error: %s" % e)
                    self.client.send(Msg.ERROR, xpddl.document(xpddl.error_to_xml(100, str(e))),
                                     answers=message.request)
                    continue
                if reply_type is not None:
                    self.client.send(reply_type, content, answers=message.request)
        finally:
            self.client.close()

    def handle(self, message):
        raise NotImplementedError

    def on_link(self, reachable):
        """The link to Monitoring went down or came back (from the heartbeat thread)."""

    def on_halt(self):
        """Monitoring says halt (from the heartbeat thread)."""
