"""The one shape of a file that cannot be used: the message names the file and the problem."""


class FileProblem(Exception):
    """Base of the config and data file errors (maps, watchtowers, tag database, offsets)."""

    def __init__(self, source, problem):
        super().__init__("%s: %s" % (source, problem))
        self.source = source
        self.problem = problem
