"""What people read: plots (``plots``), the paper run's reproduction and its tables
(``reproduce``), and the EN 50367 contact-quality verdict (``en50367``)."""
