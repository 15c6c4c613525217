import sys
import warnings

from .cli import main, show_warning

warnings.showwarning = show_warning
sys.exit(main())
