"""The paper's three tasks; each module holds one task's randomisation and success test."""
