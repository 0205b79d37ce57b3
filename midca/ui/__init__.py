"""The interfaces for people besides the command line: the console that steps the agent
(`console.py`), the shell for authors of explanation patterns (`shell.py`), both line
sessions on the standard library's `cmd` (`session.py`), and pictures in text (`show.py`)."""
