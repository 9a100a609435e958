"""The one exception type for bad input, so that the CLI can print it as one line."""


class InputError(Exception):
    """Bad input from the user: a file, a field or a value that is not what was expected.

    The message is complete and one line: ``<file or source>: <field>: <what was expected>``.
    The CLI prints it and exits with status 2, without a traceback.
    """

    def __init__(self, source: str, problem: str, field: str | None = None):
        self.source = str(source)
        self.field = field
        self.problem = problem
        where = f"{self.source}: {field}" if field else self.source
        super().__init__(f"{where}: {problem}")
