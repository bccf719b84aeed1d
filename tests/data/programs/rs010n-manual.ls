/PROG  RS010N_M
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "antpath";
PROG_SIZE	= 0;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 89;
MEMORY_SIZE	= 0;
PROTECT		= READ_WRITE;
TCD:  STACK_SIZE	= 0,
      TASK_PRIORITY	= 50,
      TIME_SLICE	= 0,
      BUSY_LAMP_OFF	= 0,
      ABORT_REQUEST	= 0,
      PAUSE_REQUEST	= 0;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/MN
   1:  ! antpath 1-85 of 85 ;
   2:  ! CNT100 if safe blend>=125mm ;
   3:  UFRAME_NUM=0 ;
   4:  UTOOL_NUM=1 ;
   5:L P[1] 250mm/sec FINE ;
   6:L P[2] 250mm/sec FINE ;
   7:L P[3] 250mm/sec FINE ;
   8:L P[4] 250mm/sec FINE ;
   9:L P[5] 250mm/sec FINE ;
  10:L P[6] 250mm/sec FINE ;
  11:L P[7] 250mm/sec FINE ;
  12:L P[8] 250mm/sec FINE ;
  13:L P[9] 250mm/sec FINE ;
  14:L P[10] 250mm/sec FINE ;
  15:L P[11] 250mm/sec FINE ;
  16:L P[12] 250mm/sec FINE ;
  17:L P[13] 250mm/sec FINE ;
  18:L P[14] 250mm/sec FINE ;
  19:L P[15] 250mm/sec FINE ;
  20:L P[16] 250mm/sec FINE ;
  21:L P[17] 250mm/sec FINE ;
  22:L P[18] 250mm/sec FINE ;
  23:L P[19] 250mm/sec FINE ;
  24:L P[20] 250mm/sec FINE ;
  25:L P[21] 250mm/sec FINE ;
  26:L P[22] 250mm/sec FINE ;
  27:L P[23] 250mm/sec FINE ;
  28:L P[24] 250mm/sec FINE ;
  29:L P[25] 250mm/sec FINE ;
  30:L P[26] 250mm/sec FINE ;
  31:L P[27] 250mm/sec FINE ;
  32:L P[28] 250mm/sec FINE ;
  33:L P[29] 250mm/sec FINE ;
  34:L P[30] 250mm/sec FINE ;
  35:L P[31] 250mm/sec FINE ;
  36:L P[32] 250mm/sec FINE ;
  37:L P[33] 250mm/sec FINE ;
  38:L P[34] 250mm/sec FINE ;
  39:L P[35] 250mm/sec FINE ;
  40:L P[36] 250mm/sec FINE ;
  41:L P[37] 250mm/sec FINE ;
  42:L P[38] 250mm/sec FINE ;
  43:L P[39] 250mm/sec FINE ;
  44:L P[40] 250mm/sec FINE ;
  45:L P[41] 250mm/sec FINE ;
  46:L P[42] 250mm/sec FINE ;
  47:L P[43] 250mm/sec FINE ;
  48:L P[44] 250mm/sec FINE ;
  49:L P[45] 250mm/sec FINE ;
  50:L P[46] 250mm/sec FINE ;
  51:L P[47] 250mm/sec FINE ;
  52:L P[48] 250mm/sec FINE ;
  53:L P[49] 250mm/sec FINE ;
  54:L P[50] 250mm/sec FINE ;
  55:L P[51] 250mm/sec FINE ;
  56:L P[52] 250mm/sec FINE ;
  57:L P[53] 250mm/sec FINE ;
  58:L P[54] 250mm/sec FINE ;
  59:L P[55] 250mm/sec FINE ;
  60:L P[56] 250mm/sec FINE ;
  61:L P[57] 250mm/sec FINE ;
  62:L P[58] 250mm/sec FINE ;
  63:L P[59] 250mm/sec FINE ;
  64:L P[60] 250mm/sec FINE ;
  65:L P[61] 250mm/sec FINE ;
  66:L P[62] 250mm/sec FINE ;
  67:L P[63] 250mm/sec FINE ;
  68:L P[64] 250mm/sec FINE ;
  69:L P[65] 250mm/sec FINE ;
  70:L P[66] 250mm/sec FINE ;
  71:L P[67] 250mm/sec FINE ;
  72:L P[68] 250mm/sec FINE ;
  73:L P[69] 250mm/sec FINE ;
  74:L P[70] 250mm/sec FINE ;
  75:L P[71] 250mm/sec FINE ;
  76:L P[72] 250mm/sec FINE ;
  77:L P[73] 250mm/sec FINE ;
  78:L P[74] 250mm/sec FINE ;
  79:L P[75] 250mm/sec FINE ;
  80:L P[76] 250mm/sec FINE ;
  81:L P[77] 250mm/sec FINE ;
  82:L P[78] 250mm/sec FINE ;
  83:L P[79] 250mm/sec FINE ;
  84:L P[80] 250mm/sec FINE ;
  85:L P[81] 250mm/sec FINE ;
  86:L P[82] 250mm/sec FINE ;
  87:L P[83] 250mm/sec FINE ;
  88:L P[84] 250mm/sec FINE ;
  89:L P[85] 250mm/sec FINE ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    425.000  mm,	Y =   -325.000  mm,	Z =    325.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    571.124  mm,	Y =   -464.913  mm,	Z =    305.151  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[3]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    580.939  mm,	Y =   -473.249  mm,	Z =    303.777  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[4]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    583.270  mm,	Y =   -474.982  mm,	Z =    303.442  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[5]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    583.921  mm,	Y =   -475.416  mm,	Z =    303.346  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[6]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    587.341  mm,	Y =   -477.499  mm,	Z =    302.837  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[7]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    591.608  mm,	Y =   -479.214  mm,	Z =    302.167  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[8]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    597.642  mm,	Y =   -479.962  mm,	Z =    301.158  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[9]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    616.757  mm,	Y =   -481.008  mm,	Z =    297.910  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[10]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    619.929  mm,	Y =   -481.072  mm,	Z =    297.367  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[11]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    733.025  mm,	Y =   -480.356  mm,	Z =    278.479  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[12]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    751.358  mm,	Y =   -479.984  mm,	Z =    275.458  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[13]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    752.960  mm,	Y =   -479.865  mm,	Z =    275.274  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[14]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    754.029  mm,	Y =   -479.741  mm,	Z =    275.177  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[15]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    755.098  mm,	Y =   -479.581  mm,	Z =    275.102  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[16]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    756.161  mm,	Y =   -479.384  mm,	Z =    275.048  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[17]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    759.318  mm,	Y =   -478.602  mm,	Z =    275.003  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[18]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    761.664  mm,	Y =   -477.671  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[19]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    763.909  mm,	Y =   -476.616  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[20]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    766.661  mm,	Y =   -475.046  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[21]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    768.321  mm,	Y =   -473.797  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[22]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    769.776  mm,	Y =   -472.572  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[23]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    771.318  mm,	Y =   -471.159  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[24]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    774.367  mm,	Y =   -468.294  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[25]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    925.000  mm,	Y =   -325.000  mm,	Z =    275.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[26]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.405  mm,	Y =    187.811  mm,	Z =    339.177  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[27]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.661  mm,	Y =    190.925  mm,	Z =    339.567  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[28]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.778  mm,	Y =    192.661  mm,	Z =    339.784  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[29]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.837  mm,	Y =    193.685  mm,	Z =    339.912  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[30]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.902  mm,	Y =    195.083  mm,	Z =    340.087  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[31]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.951  mm,	Y =    196.481  mm,	Z =    340.262  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[32]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.985  mm,	Y =    197.864  mm,	Z =    340.435  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[33]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    970.004  mm,	Y =    199.898  mm,	Z =    340.689  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[34]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    970.000  mm,	Y =    201.297  mm,	Z =    340.864  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[35]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.955  mm,	Y =    203.395  mm,	Z =    341.127  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[36]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.908  mm,	Y =    204.794  mm,	Z =    341.302  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[37]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.882  mm,	Y =    205.412  mm,	Z =    341.379  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[38]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.811  mm,	Y =    206.776  mm,	Z =    341.550  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[39]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.754  mm,	Y =    207.751  mm,	Z =    341.671  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[40]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.731  mm,	Y =    208.125  mm,	Z =    341.718  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[41]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.543  mm,	Y =    210.541  mm,	Z =    342.020  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[42]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.392  mm,	Y =    212.096  mm,	Z =    342.214  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[43]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.225  mm,	Y =    213.648  mm,	Z =    342.408  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[44]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    969.037  mm,	Y =    215.199  mm,	Z =    342.602  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[45]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    968.829  mm,	Y =    216.746  mm,	Z =    342.795  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[46]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    968.672  mm,	Y =    217.813  mm,	Z =    342.929  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[47]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    968.525  mm,	Y =    218.767  mm,	Z =    343.048  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[48]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    968.332  mm,	Y =    219.974  mm,	Z =    343.199  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[49]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    968.167  mm,	Y =    220.925  mm,	Z =    343.317  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[50]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    967.815  mm,	Y =    222.825  mm,	Z =    343.555  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[51]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    967.146  mm,	Y =    226.320  mm,	Z =    343.991  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[52]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    965.071  mm,	Y =    234.377  mm,	Z =    344.997  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[53]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    963.794  mm,	Y =    238.300  mm,	Z =    345.486  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[54]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    962.336  mm,	Y =    242.206  mm,	Z =    345.973  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[55]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    955.018  mm,	Y =    261.732  mm,	Z =    348.408  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[56]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =    875.000  mm,	Y =    475.000  mm,	Z =    375.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[57]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1192.929  mm,	Y =    -13.562  mm,	Z =    518.131  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[58]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1193.441  mm,	Y =    -14.361  mm,	Z =    518.364  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[59]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1195.985  mm,	Y =    -18.370  mm,	Z =    519.529  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[60]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1197.835  mm,	Y =    -21.424  mm,	Z =    520.404  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[61]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1199.013  mm,	Y =    -23.486  mm,	Z =    520.985  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[62]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1199.944  mm,	Y =    -25.140  mm,	Z =    521.449  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[63]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1201.313  mm,	Y =    -27.640  mm,	Z =    522.144  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[64]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1203.249  mm,	Y =    -31.451  mm,	Z =    523.183  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[65]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1203.670  mm,	Y =    -32.311  mm,	Z =    523.415  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[66]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1205.744  mm,	Y =    -36.635  mm,	Z =    524.576  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[67]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1206.345  mm,	Y =    -37.998  mm,	Z =    524.935  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[68]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1206.721  mm,	Y =    -38.880  mm,	Z =    525.165  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[69]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1207.089  mm,	Y =    -39.765  mm,	Z =    525.394  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[70]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1208.892  mm,	Y =    -44.212  mm,	Z =    526.541  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[71]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1211.311  mm,	Y =    -50.767  mm,	Z =    528.198  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[72]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1212.502  mm,	Y =    -54.418  mm,	Z =    529.098  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[73]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1213.547  mm,	Y =    -58.094  mm,	Z =    529.983  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[74]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1214.193  mm,	Y =    -60.409  mm,	Z =    530.538  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[75]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1215.991  mm,	Y =    -67.382  mm,	Z =    532.189  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[76]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1216.365  mm,	Y =    -69.258  mm,	Z =    532.618  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[77]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1217.264  mm,	Y =    -73.989  mm,	Z =    533.693  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[78]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1218.018  mm,	Y =    -78.957  mm,	Z =    534.794  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[79]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1218.533  mm,	Y =    -82.741  mm,	Z =    535.624  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[80]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1218.761  mm,	Y =    -84.636  mm,	Z =    536.036  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[81]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1219.184  mm,	Y =    -89.396  mm,	Z =    537.048  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[82]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1219.443  mm,	Y =    -93.207  mm,	Z =    537.848  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[83]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1219.528  mm,	Y =    -95.119  mm,	Z =    538.242  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[84]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1219.670  mm,	Y =    -98.945  mm,	Z =    539.028  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
P[85]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   1225.000  mm,	Y =   -275.000  mm,	Z =    575.000  mm,
	W =   180.0000 deg,	P =     0.0000 deg,	R =     0.0000 deg
};
/END
