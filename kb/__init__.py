"""The knowledge bases (logic files); a package only so that they ship and are found at run time."""
