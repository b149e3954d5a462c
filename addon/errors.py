# SPDX-License-Identifier: GPL-3.0-or-later
"""The one exception type operators report to the user (its message says what to do first)."""


class UserError(Exception):
    """A problem the user can fix; the message says how."""
